#pragma once
// Camera and pointer geometry shared by the front ends: an orbit camera for the desktop, rays
// from pixels, a virtual trackball that turns a mouse drag into the rotate command's axes, and
// picking of control points and parts along a ray (the desktop's mouse ray, VR's gaze ray).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "semcage/core/edit_session.h"
#include "semcage/core/mesh.h"

namespace semcage::view {

/// A ray in world space.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  ///< unit
};

/// An orbit camera: looks at `target` from `distance`, at `yaw` about +y and `pitch` above the
/// horizon (radians). Right-handed, y up; OpenGL clip conventions.
struct OrbitCamera {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double distance = 3.0;
  double yaw = 0.0, pitch = 0.0;
  double fov_y = 0.8;        ///< vertical field of view, radians
  double near_ratio = 1e-3;  ///< near plane = near_ratio * distance

  Eigen::Vector3d eye() const;   ///< the eye's position, world space
  Eigen::Matrix4d view() const;  ///< world -> eye
  /// eye -> clip for a viewport `aspect` = width / height; the far plane at 100 x distance.
  Eigen::Matrix4d projection(double aspect) const;

  void orbit(double d_yaw, double d_pitch);  ///< pitch is clamped short of the poles
  /// Moves target and eye by a drag of (dx, dy) pixels in a viewport `height` pixels tall.
  void pan(double dx, double dy, double height);
  void zoom(double factor);  ///< distance *= factor
  /// Frames the bounding box of P (#P by 3) so it fills the view.
  void frame(const MatrixX3d& P);
};

/// The ray through pixel (x, y) (origin top-left, in pixels) of a width x height viewport, for a camera's
/// `view` (world -> eye) and `projection` (eye -> clip).
Ray pixel_ray(const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection, double x, double y, double width,
              double height);

/// World-space translation for a drag of (dx, dy) pixels of something at `depth` along the
/// view axis: in the view plane, or along the view direction when `along_depth`. `fov_y` in radians,
/// `height` the viewport's in pixels, `depth` in world units.
Eigen::Vector3d drag_translation(const Eigen::Matrix4d& view, double fov_y, double height, double depth, double dx,
                                 double dy, bool along_depth);

/// The virtual trackball (K. Shoemake's arcball): the unit vector on the ball under pixel (x, y),
/// in world space. A drag from p0 to p1 is the rotation from a_s = ball(p0) to a_e = ball(p1).
Eigen::Vector3d trackball_vector(const Eigen::Matrix4d& view, double x, double y, double width, double height);

/// What pick() hit.
struct Pick {
  enum class Kind { None, Point, Face } kind = Kind::None;
  int index = -1;  ///< control point or face
  double t = 0.0;  ///< ray parameter of the hit
};

/// The nearest hit of the ray: a control point (sphere of `radius` about each row of C, #C by 3)
/// or a face of the mesh (V #V by 3, F #F by 3). Control points win only when in front of the
/// surface, so the user hovers what they see.
Pick pick(const Ray& ray, const MatrixX3d& C, double radius, const MatrixX3d& V, const MatrixX3i& F);

/// What a ray (the mouse's, the gaze's) hovers in a session: the control point it hits (spheres
/// of `radius`, when control points are shown) or the part, at the session's level, of the face
/// it hits (the last such part, as drawn), or nothing.
Hover hover_target(const Ray& ray, const EditSession& session, double radius);

/// Nearest face of (V #V by 3, F #F by 3) hit by the ray, as (face, ray parameter t), or nullopt
/// (Möller-Trumbore, both sides).
std::optional<std::pair<int, double>> ray_mesh(const Ray& ray, const MatrixX3d& V, const MatrixX3i& F);

/// Whether the segment from `eye` to `point` is blocked by the mesh (V #V by 3, F #F by 3), stopping
/// `margin` (world units) short.
bool occluded(const Eigen::Vector3d& eye, const Eigen::Vector3d& point, double margin, const MatrixX3d& V,
              const MatrixX3i& F);

}  // namespace semcage::view
