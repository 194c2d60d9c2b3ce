#pragma once
// Tracked hands as the gesture recogniser sees them: per hand and per frame the 26 joints of
// OpenXR's XR_EXT_hand_tracking, in its order and conventions, without any OpenXR header. A VR
// front end copies XrHandJointLocationEXT into JointLocation field by field; recorded streams
// (gestures/hand_stream.h) and synthetic hands (gestures/synthetic_hand.h) produce the same type.
//
// Conventions (those of XR_EXT_hand_tracking):
// - positions in metres in one world space (the XR base space, e.g. LOCAL or STAGE), +Y up;
// - a joint's orientation is that of the bone towards the finger tip: its +Z axis points from
//   the tip back along the bone, +Y out of the back of the finger (the nail side), +X = Y x Z;
//   for the palm and wrist, -Z points towards the fingers and +Y out of the back of the hand.
//   The palm's normal (out of the palm side) is therefore -Y of the palm orientation.
// - the palm joint is at the centre of the middle finger's metacarpal.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string_view>

namespace semcage::gestures {

/// The 26 joints in XR_EXT_hand_tracking order (the values are XrHandJointEXT's).
enum class HandJoint : int {
  Palm = 0,
  Wrist = 1,
  ThumbMetacarpal = 2,
  ThumbProximal = 3,
  ThumbDistal = 4,
  ThumbTip = 5,
  IndexMetacarpal = 6,
  IndexProximal = 7,
  IndexIntermediate = 8,
  IndexDistal = 9,
  IndexTip = 10,
  MiddleMetacarpal = 11,
  MiddleProximal = 12,
  MiddleIntermediate = 13,
  MiddleDistal = 14,
  MiddleTip = 15,
  RingMetacarpal = 16,
  RingProximal = 17,
  RingIntermediate = 18,
  RingDistal = 19,
  RingTip = 20,
  LittleMetacarpal = 21,
  LittleProximal = 22,
  LittleIntermediate = 23,
  LittleDistal = 24,
  LittleTip = 25,
};

/// XR_HAND_JOINT_COUNT_EXT.
inline constexpr int kJointCount = 26;

/// The fingers, thumb first: the order of every per-finger array.
enum class Finger : int { Thumb = 0, Index = 1, Middle = 2, Ring = 3, Little = 4 };
inline constexpr int kFingerCount = 5;

/// Which hand. Left is 0 and right is 1 wherever hands are indexed.
enum class Side : int { Left = 0, Right = 1 };

/// The joints of a finger from the wrist outwards: 4 for the thumb (metacarpal, proximal,
/// distal, tip), 5 for the others (metacarpal, proximal, intermediate, distal, tip).
constexpr int finger_joint_count(Finger f) { return f == Finger::Thumb ? 4 : 5; }
/// The k-th joint of finger f, k in [0, finger_joint_count(f)).
constexpr HandJoint finger_joint(Finger f, int k) {
  return static_cast<HandJoint>(f == Finger::Thumb ? 2 + k : 6 + 5 * (static_cast<int>(f) - 1) + k);
}
/// The tip joint of finger f.
constexpr HandJoint finger_tip(Finger f) { return finger_joint(f, finger_joint_count(f) - 1); }
/// The joint's index in HandFrame::joints.
constexpr int index_of(HandJoint j) { return static_cast<int>(j); }

/// "palm", "thumb tip", "index intermediate", ... for messages. Out-of-range values give "joint?".
std::string_view joint_name(int joint);

/// Location flags: the bit values of XrSpaceLocationFlags, so a front end copies them unchanged.
namespace joint_flags {
inline constexpr std::uint32_t kOrientationValid = 0x1;
inline constexpr std::uint32_t kPositionValid = 0x2;
inline constexpr std::uint32_t kOrientationTracked = 0x4;
inline constexpr std::uint32_t kPositionTracked = 0x8;
inline constexpr std::uint32_t kAll = 0xF;
}  // namespace joint_flags

/// One joint in one frame (XrHandJointLocationEXT).
struct JointLocation {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< metres, world space
  /// Unit quaternion of the joint frame in world space (see the conventions above). Readers
  /// keep what they read; users normalise.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double radius = 0.0;      ///< metres: the distance from the joint to the skin
  std::uint32_t flags = 0;  ///< joint_flags bits

  bool position_valid() const { return (flags & joint_flags::kPositionValid) != 0; }
  bool orientation_valid() const { return (flags & joint_flags::kOrientationValid) != 0; }
  bool position_tracked() const { return (flags & joint_flags::kPositionTracked) != 0; }
};

/// One hand in one frame (XrHandJointLocationsEXT). When `active` is false the joints mean
/// nothing (the runtime lost the hand).
struct HandFrame {
  bool active = false;
  std::array<JointLocation, kJointCount> joints{};

  const JointLocation& operator[](HandJoint j) const { return joints[static_cast<std::size_t>(j)]; }
  JointLocation& operator[](HandJoint j) { return joints[static_cast<std::size_t>(j)]; }
};

/// The user's view: the head pose (XR VIEW space located in the base space: -Z forward, +Y up)
/// and the field of view as XrFovf's four angles in radians (left and down are negative). The
/// recogniser uses it for "in the middle of the view" and "leaves the field of view".
struct View {
  bool valid = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< metres
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double angle_left = -0.785, angle_right = 0.785;  ///< radians, about the view's +Y
  double angle_up = 0.698, angle_down = -0.698;     ///< radians, about the view's +X

  Eigen::Vector3d forward() const { return orientation.normalized() * Eigen::Vector3d(0, 0, -1); }
  /// Angle (radians) between the view direction and the direction to p; pi when p is the eye.
  double angle_from_centre(const Eigen::Vector3d& p) const;
  /// Whether p is inside the view frustum shrunk by `margin` radians on every side.
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;
};

/// Everything one frame of hand tracking gives: both hands and the view at time t.
struct TrackingFrame {
  double t = 0.0;  ///< seconds, strictly increasing along a stream
  View view;
  HandFrame left, right;

  /// The hand on side s.
  const HandFrame& hand(Side s) const { return s == Side::Left ? left : right; }
  HandFrame& hand(Side s) { return s == Side::Left ? left : right; }
};

}  // namespace semcage::gestures
