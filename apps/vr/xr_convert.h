#pragma once
// OpenXR's locations into the types of the gesture library and the renderer, field by field:
// hand joints (XR_EXT_hand_tracking) into gestures::HandFrame, the located head and eyes into
// gestures::View, eye poses and fields of view into GL view and projection matrices, and the
// tracked hands into the renderer's capsule hands. No GL here, and no session: the tests call
// these directly.

#include <openxr/openxr.h>

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "semcage/gestures/gesture_edits.h"
#include "semcage/gestures/gesture_recognizer.h"
#include "semcage/gestures/hand.h"
#include "semcage/view/appearance.h"

namespace semcage::vr {

/// XrTime (nanoseconds) in seconds: double(t) / 1e9. The test runtime turns a stream's time T
/// into llround(T * 1e9), so a stream whose times are n / 1e9 comes back exactly.
double to_seconds(XrTime t);

inline Eigen::Vector3d to_eigen(const XrVector3f& v) { return {v.x, v.y, v.z}; }
inline Eigen::Quaterniond to_eigen(const XrQuaternionf& q) { return {q.w, q.x, q.y, q.z}; }

/// One hand: isActive and the 26 joints (pose, radius, XrSpaceLocationFlags unchanged).
/// `locations.jointCount` must be XR_HAND_JOINT_COUNT_EXT; joints beyond it are left invalid.
gestures::HandFrame to_hand_frame(const XrHandJointLocationsEXT& locations);

/// The view: the head (VIEW space located in the base space; valid when its position and
/// orientation are) and, for the field of view, the union of the eyes' (XrFovf angles).
gestures::View to_view(const XrSpaceLocation& head, std::span<const XrView> eyes);

/// world = placement (scale s, rotation R, translation t) as a 4x4: [sR t; 0 1].
Eigen::Matrix4d placement_matrix(const gestures::ModelPlacement& placement);
/// The view matrix of an eye at `pose` (the inverse of its rigid transform).
Eigen::Matrix4d eye_view_matrix(const XrPosef& pose);
/// An OpenGL projection (clip z in [-1, 1]) of the asymmetric frustum of `fov`, with near and
/// far planes in metres.
Eigen::Matrix4d projection_from_fov(const XrFovf& fov, double near_m, double far_m);

/// The tracked hands as capsule hands in model coordinates (as HandReplay::capsules draws a
/// replayed stream): a sphere per valid joint but the palm, a capsule per bone between valid
/// joints; the hand(s) of the active gesture green (white while `flash`), otherwise left blue
/// and right orange.
std::vector<view::Capsule> capsule_hands(const gestures::TrackingFrame& frame,
                                         const gestures::GestureRecognizer& recognizer,
                                         const gestures::ModelPlacement& placement, bool flash);

}  // namespace semcage::vr
