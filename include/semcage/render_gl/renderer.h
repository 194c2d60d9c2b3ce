#pragma once
// The OpenGL 3.3 core renderer of the visualisation manager (Scalas et al. 2020, §4.3): the model
// shaded and coloured by part (or by one control point's weights), the cage as a wireframe, the
// control points as spheres, hidden selected/hovered control points marked through the model.
//
// It draws into a framebuffer it is given, with a view and projection it is given, so the
// desktop window, headless screenshots and each eye of the VR app share it. It needs a current
// GL 3.3 core context whose functions glad has loaded. Uploads are split by what changes: the
// topology once per model, positions per edit, colours when the level or selection changes.

#include <cstdint>
#include <vector>

#include <glad/gl.h>

#include "semcage/core/asset_look.h"
#include "semcage/core/mesh.h"
#include "semcage/view/appearance.h"

namespace semcage::render {

/// 8-bit RGB colours, one row per face or vertex.
using Colors = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3>;

/// Where a frame is drawn: a framebuffer and the viewport in it, in pixels.
struct FrameTarget {
  GLuint framebuffer = 0;                   ///< 0: the default framebuffer
  int x = 0, y = 0, width = 0, height = 0;  ///< viewport
};

/// What draw() shows, and how.
struct DrawOptions {
  bool show_cage = true;
  bool show_control_points = true;
  bool show_hands = true;        ///< the capsules of update_capsules (tracked hands)
  bool heat_map = false;         ///< colour by update_vertex_colors instead of per-face colours
  bool asset_look = false;       ///< the asset as its author made it (set_asset_look), not the parts
  float point_radius = 0.02f;    ///< world units (editors default to 2 % of the diagonal)
  float cage_line_width = 1.5f;  ///< pixels
  Rgb background{38, 40, 46};
  Rgb cage_color{235, 235, 235};
  Rgb occluded_color{255, 220, 0};
  bool clear = true;
};

/// The renderer (see the top of this file); it needs its GL context current for its whole life.
class Renderer {
public:
  /// Compiles its shaders and makes its buffers; throws GlError with the log when a shader fails.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// The model's faces (#F by 3) and the cage's faces (#CF by 3). Call once per model.
  void set_topology(const MatrixX3i& mesh_faces, const MatrixX3i& cage_faces);
  /// Deformed mesh positions (#V by 3); normals are recomputed here.
  void update_mesh(const MatrixX3d& V);
  /// Per-face colours (#F by 3), e.g. view::face_colors.
  void update_face_colors(const Colors& colors);
  /// Per-vertex colours (#V by 3) for the heat map, e.g. view::weight_heat_map.
  void update_vertex_colors(const Colors& colors);
  /// The asset's own look (uv and tint #V rows, face_material #F): drawn instead of the part colours
  /// when DrawOptions::asset_look is set. Its textures are packed into one atlas (each at most 2048
  /// pixels a side). Call after set_topology, once per model.
  void set_asset_look(const AssetLook& look);
  bool has_asset_look() const { return has_asset_look_; }
  /// Cage positions (#C by 3) and how each control point looks.
  void update_cage(const MatrixX3d& C, const std::vector<view::ControlPointLook>& looks,
                   const view::AppearanceOptions& appearance = {});

  /// Capsules (tracked hands), replaced each call; usually every frame.
  void update_capsules(const std::vector<view::Capsule>& capsules);

  /// Draws what was last uploaded into `target`, with `view` (world -> eye) and `projection` (eye -> clip).
  void draw(const FrameTarget& target, const Eigen::Matrix4f& view, const Eigen::Matrix4f& projection,
            const DrawOptions& options) const;

private:
  GLuint mesh_vao_ = 0, mesh_positions_ = 0, mesh_normals_ = 0, mesh_colors_ = 0, mesh_indices_ = 0;
  GLuint face_color_buffer_ = 0, face_color_texture_ = 0;
  GLuint mesh_uv_ = 0, mesh_tint_ = 0, face_look_buffer_ = 0, face_look_texture_ = 0, atlas_ = 0;
  bool has_asset_look_ = false;
  GLuint cage_vao_ = 0, cage_positions_ = 0, cage_edges_ = 0;
  GLuint sphere_vao_ = 0, instances_ = 0;
  GLuint capsule_vao_ = 0, capsules_ = 0;
  GLuint mesh_program_ = 0, line_program_ = 0, point_program_ = 0, capsule_program_ = 0;
  GLsizei capsule_count_ = 0;
  GLsizeiptr mesh_buffer_bytes_ = -1;
  GLsizei mesh_index_count_ = 0, cage_edge_count_ = 0;
  GLsizei instance_count_ = 0, occluded_instance_count_ = 0;
  MatrixX3i faces_;
  std::vector<float> scratch_positions_, scratch_normals_;
};

/// Column-major float copies of Eigen double matrices, for uniforms.
Eigen::Matrix4f to_float(const Eigen::Matrix4d& m);

}  // namespace semcage::render
