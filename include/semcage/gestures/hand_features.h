#pragma once
// Per-hand shape features for gesture recognition, from the 26 joints of one hand per frame:
// joint positions through the 1€ filter (Casiez et al. 2012) -- the palm's position and
// orientation in the world, every joint in the palm's frame, so the hand's motion and its
// shape are smoothed apart --
// then per-finger curl, grab
// strength, pinch distance, the palm's position, normal and velocity, each with its hysteretic
// state (gesture_options.h).
//
// Curl of a finger is its total flexion over its full flexion: for index .. little the angles
// at the three joints (MCP: metacarpal to proximal phalanx, with the sideways spread removed;
// PIP; DIP) over 250° (85 + 100 + 65, a tight fist); for the thumb its MCP and IP angles over
// 120° (50 + 70). Angles rather than tip distances make curl independent of hand size.
// Grab strength is the mean curl of index .. little (as Leap Motion's: the thumb does not count).

#include <array>
#include <optional>

#include "semcage/gestures/gesture_options.h"
#include "semcage/gestures/hand.h"
#include "semcage/gestures/one_euro_filter.h"

namespace semcage::gestures {

/// One finger in the current frame.
struct FingerState {
  double curl = 0.0;      ///< 0 straight .. 1 fully curled; last known value
  bool known = false;     ///< its joints were usable this frame
  bool extended = false;  ///< hysteretic: options.finger_extended
  bool curled = false;    ///< hysteretic: options.finger_curled (thumb: options.thumb_curled)
};

/// What one hand looks like in the current frame. Values marked "last known" keep their value
/// while the joints they need are unusable; the matching *_known flag says so. While the hand
/// is not present, everything but present, lost_for and discontinuity (false) is as of the last
/// frame it was.
struct HandFeatures {
  bool present = false;   ///< tracked this frame (active, with a usable wrist or palm)
  double lost_for = 0.0;  ///< s since the hand was last present (0 when present)
  /// This frame starts a new track: the hand came back after more than tracking_grace, or
  /// came back within it but at least reacquire_jump away. Filters were restarted; gestures
  /// that used the hand must end.
  bool discontinuity = false;

  std::array<FingerState, kFingerCount> fingers{};  ///< thumb, index, middle, ring, little
  double grab = 0.0;                                ///< mean curl of index .. little; last known
  bool grab_known = false;                          ///< index .. little were all usable this frame
  bool fist = false;                                ///< hysteretic on grab
  bool open = false;                                ///< index .. little extended and the thumb not curled
  bool pointing = false;                            ///< index extended, middle, ring and little curled
  bool open_firm = false;                           ///< open, with every finger inside the `enter` thresholds
  bool pointing_firm = false;                       ///< pointing, with every finger inside the `enter` thresholds

  double pinch_distance = 1.0;                            ///< m, thumb tip to index tip; last known
  bool pinch_known = false;                               ///< thumb tip and index tip were usable this frame
  bool pinching = false;                                  ///< hysteretic, and only after the hand was seen not pinching
  double pinch_since = 0.0;                               ///< s, when the current pinch began
  Eigen::Vector3d pinch_point = Eigen::Vector3d::Zero();  ///< midpoint of the two tips; last known

  bool palm_known = false;  ///< the palm anchor has a filtered value (palm_position, palm_velocity)
  Eigen::Vector3d palm_position = Eigen::Vector3d::Zero();  ///< m, filtered; last known
  Eigen::Vector3d palm_normal = Eigen::Vector3d(0, -1, 0);  ///< unit, out of the palm; last known
  Eigen::Vector3d palm_velocity = Eigen::Vector3d::Zero();  ///< m/s, low-passed; last known
  /// The palm's orientation (hand.h conventions), filtered; identity until the runtime gives one.
  /// palm_position + palm_orientation * p carries a point p fixed in the hand to the world.
  Eigen::Quaterniond palm_orientation = Eigen::Quaterniond::Identity();
  bool orientation_known = false;  ///< the runtime has given a palm orientation on this track
  bool palm_down = false;          ///< hysteretic on palm_normal . -up
  bool still = false;              ///< hysteretic on |palm_velocity|

  bool direction_known = false;                           ///< wrist and middle knuckle were usable this frame
  Eigen::Vector3d direction = Eigen::Vector3d(0, 0, -1);  ///< unit, wrist to middle knuckle; last known
  bool raised = false;                                    ///< hysteretic on direction . up (options.hand_raised)

  bool index_tip_known = false;                         ///< the index tip was usable this frame
  Eigen::Vector3d index_tip = Eigen::Vector3d::Zero();  ///< m, filtered; last known
};

/// Filters one hand's joints and computes its features, frame after frame. Never allocates.
class HandTracker {
public:
  /// A tracker for the hand on `side` (which decides the palm normal's sign), with `options`'
  /// filters and thresholds. Throws nothing.
  explicit HandTracker(Side side = Side::Right, const GestureOptions& options = {});

  /// New filter parameters and thresholds; filtered values and states are kept. Throws nothing.
  void set_options(const GestureOptions& options);
  /// Forgets everything (filters, states): the next frame starts a new track.
  void reset();

  /// Takes the hand's joints at time t (s; increasing from call to call) and returns the
  /// features (the same object as features()). `frame` holds #joints (26) locations in
  /// XR_EXT_hand_tracking order, m, world; an inactive frame or one without a usable palm or
  /// wrist marks the hand lost. Joints with non-finite positions are unusable. Throws nothing.
  const HandFeatures& update(const HandFrame& frame, double t);

  /// The features as of the last update.
  const HandFeatures& features() const { return f_; }
  /// The hand this tracker follows.
  Side side() const { return side_; }
  /// Filtered joint positions (m, world), #joints (26) entries in XR order; meaningful where
  /// usable(j).
  const std::array<Eigen::Vector3d, kJointCount>& joints() const { return x_; }
  /// Whether joint `joint` (an index_of(HandJoint), 0 <= joint < kJointCount; not checked) has
  /// a meaningful filtered position.
  bool usable(int joint) const { return usable_[static_cast<std::size_t>(joint)]; }

private:
  /// The joint can be taken: its position is valid (and tracked, if options ask), and finite.
  bool sane(const JointLocation& j) const;
  /// Starts a new track: filters restarted, states measured on the old track forgotten.
  void restart_filters();
  /// The anchor (m, world) the hand's motion is measured by at time t (s): the palm joint when
  /// palm_sane, else the wrist carried by palm_from_wrist_, which it keeps up to date.
  Eigen::Vector3d choose_anchor(const HandFrame& frame, bool palm_sane, double t);
  /// Marks the hand present at time t (s), restarting the filters (a discontinuity) after a
  /// long loss or a jump of `anchor` (m, world) on reacquisition.
  void continue_track(const Eigen::Vector3d& anchor, double t);
  /// Filters the anchor, the palm orientation and each joint in the palm's frame; sets x_
  /// (#joints, m, world) and usable_ (one entry per joint).
  void filter_joints(const HandFrame& frame, const Eigen::Vector3d& anchor, double t);
  /// Every feature of f_ from the filtered joints x_ (where usable_) at time t (s), in steps:
  void compute_features(const HandFrame& frame, double t);
  /// Curl, extended and curled of each finger; `across` (unit, little to index knuckle) is the
  /// palm's across axis, meaningful when across_known.
  void update_fingers(const Eigen::Vector3d& across, bool across_known);
  /// Grab, fist, open, pointing and their firm variants, from the fingers' states.
  void update_hand_shape();
  /// Pinch distance, point and the hysteretic, armed pinch state; t (s) marks a pinch's start.
  void update_pinch(double t);
  /// Direction (wrist to middle knuckle) and raised.
  void update_direction();
  /// Palm position, velocity (low-passed to time t, s) and still; palm normal (unit, nullopt
  /// when unknown this frame) and palm_down.
  void update_palm(double t, const std::optional<Eigen::Vector3d>& normal);

  Side side_;
  GestureOptions o_;
  OneEuroFilter anchor_;                                       ///< the palm, in the world
  OneEuroRotationFilter rotation_;                             ///< the palm's orientation
  Eigen::Vector3d palm_from_wrist_ = Eigen::Vector3d::Zero();  ///< m, world: palm minus wrist
  bool palm_from_wrist_known_ = false;
  double mismatch_since_ = 0.0;                              ///< s, the last time palm and wrist agreed
  std::array<OneEuroFilter, kJointCount> filters_{};         ///< each joint relative to the anchor
  std::array<Eigen::Vector3d, kJointCount> x_{};             ///< m, world: filtered joints, where usable_
  std::array<double, kJointCount> last_valid_{};             ///< s, when each joint was last taken
  std::array<bool, kJointCount> usable_{};                   ///< one entry per joint: x_ is meaningful
  bool ever_present_ = false;                                ///< the hand was present since the last reset
  bool was_present_ = false;                                 ///< present in the previous frame
  double last_present_t_ = 0.0;                              ///< s, the last frame it was present
  double last_t_ = 0.0;                                      ///< s, the previous update
  bool pinch_armed_ = false;                                 ///< the hand was seen not pinching since the last pinch
  bool velocity_started_ = false;                            ///< velocity_palm_ holds a position
  double velocity_t_ = 0.0;                                  ///< s, when velocity_palm_ was taken
  Eigen::Vector3d velocity_palm_ = Eigen::Vector3d::Zero();  ///< m, world: the palm position then
  HandFeatures f_;                                           ///< the features, as returned
};

}  // namespace semcage::gestures
