#pragma once
// Every threshold of the gesture recogniser, in one struct, with its default and the reason for
// it. docs/gestures.md discusses them against the authors' values (Scalas et al. 2020, §4.4:
// Leap Motion grab strength > 0.95 for a fist, < 0.01 for an open hand; ±5 % scaling per frame;
// swipe at palm speed ±2; translation = 5 x index-tip delta) and the published pinch thresholds
// (Ultraleap: engage at 3 cm, release at 4 cm; MRTK: 2 cm / 5 cm).
//
// Units: metres, seconds, radians; "curl" is 0 for a straight finger and 1 for a fully curled
// one (see hand_features.h). Every boolean hand state switches with hysteresis: it turns on when
// its value crosses `enter` and off only when it crosses `leave` back, so noise around one
// threshold cannot make it chatter.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "semcage/gestures/hand.h"
#include "semcage/gestures/one_euro_filter.h"

namespace semcage::gestures {

/// A hysteresis band: the state turns on when the value crosses `enter` and off when it crosses
/// `leave`. For "above" states (a fist: grab strength high) enter > leave; for "below" states (a
/// pinch: distance small) enter < leave.
struct Hysteresis {
  double enter = 0.0;
  double leave = 0.0;

  /// Next state of an "above" state (on while value is high).
  bool above(bool state, double value) const { return state ? value > leave : value >= enter; }
  /// Next state of a "below" state (on while value is low).
  bool below(bool state, double value) const { return state ? value < leave : value <= enter; }
};

/// Degrees to radians.
inline double degrees(double d) { return d * std::numbers::pi / 180.0; }

/// The recogniser's thresholds (see the top of this file); each default's reason is given where it is set.
struct GestureOptions {
  // ---- Input hygiene -------------------------------------------------------------------------
  /// World up (OpenXR LOCAL and STAGE spaces: +Y). Palm-down and vertical swipes are measured
  /// against it.
  Eigen::Vector3d up{0.0, 1.0, 0.0};
  /// Use only joints whose position is *tracked*, not merely valid. Off: runtimes report
  /// inferred (valid, untracked) joints for occluded fingers, and they are good enough for shape.
  bool require_tracked = false;
  /// m. A valid joint farther than this from the palm is a tracker glitch and is ignored (the
  /// longest real distance, palm to middle tip, is about 0.15 m on a large hand).
  double max_joint_distance = 0.25;
  /// m/s and m. A joint sample farther from its filtered position relative to the palm than
  /// max_joint_jitter + max_joint_speed * dt is an outlier (a one-frame spike) and is skipped;
  /// a finger flicked fast moves at about 2 m/s relative to the palm, tracker jitter is a few mm.
  double max_joint_speed = 3.0;
  double max_joint_jitter = 0.015;
  /// m. The palm and the wrist are rigidly joined: when they disagree with their usual offset by
  /// more than this (five times the jitter of two joints), one of them is a glitch.
  double max_rigid_mismatch = 0.03;
  /// s. A joint that went invalid keeps its last filtered position this long (a few frames of
  /// occlusion are not a change of hand shape); after that it is unknown and its filter restarts.
  double joint_hold = 0.1;
  /// s. A hand lost for up to this long keeps its gesture (held, no updates); lost for longer,
  /// the gesture ends where it was. Tracking loss in 1-4 frames is common when fingers overlap.
  double tracking_grace = 0.15;
  /// m and m/s. When a hand lost for dt comes back farther than reacquire_jump + max_hand_speed
  /// * dt from where it was lost, the runtime has re-localised it rather than followed it: its
  /// filters restart and its gesture ends where it was (3 m/s is a brisk swipe's peak).
  double reacquire_jump = 0.05;
  double max_hand_speed = 3.0;

  // ---- Filtering -----------------------------------------------------------------------------
  /// The 1€ filter on the palm (the hand's motion). min_cutoff 1.5 Hz takes 2 mm of jitter down
  /// to about 0.5 mm at rest at 90 Hz; beta 4 /m raises the cutoff to about 10 Hz at 2 m/s, so a
  /// swipe lags by about 1.5 cm rather than 20 cm.
  OneEuroParameters filter{1.5, 4.0, 1.0};
  /// The 1€ filter on every joint in the palm's frame (the hand's shape). Fingers move slowly
  /// relative to the palm (0.1-0.3 m/s when a hand opens), so beta is higher: at 0.15 m/s the
  /// cutoff is 4.5 Hz, and a finger that has just straightened has settled by the time a drag
  /// engages; with beta 4 it still lagged by millimetres then, and the drag started off by that.
  OneEuroParameters shape_filter{1.5, 20.0, 1.0};
  /// The 1€ filter on the palm's orientation, beta in Hz per rad/s: 2.5 Hz at 1 rad/s.
  OneEuroParameters rotation_filter{1.5, 1.0, 1.0};
  /// Hz. The palm velocity is the difference of filtered palm positions, low-passed at this cutoff:
  /// high enough to see the peak of a 0.2 s swipe, low enough for a still hand to read < 0.05 m/s.
  double velocity_cutoff = 8.0;

  // ---- Hand shape ----------------------------------------------------------------------------
  // A pose is *firm* while its values are inside the `enter` thresholds; between `enter` and
  // `leave` the pose is forming or dissolving. Continuous gestures follow the hand only while
  // their pose is firm and hold their value in between, so the motion of opening a hand or
  // parting a pinch, before the pose is released, does not move the edit.
  /// Curl of a finger (index .. little): extended below 0.25, no longer above 0.35. A relaxed
  /// hand curls about 0.3-0.5, so it is neither extended nor curled.
  Hysteresis finger_extended{0.25, 0.35};
  /// Curl of a finger: curled above 0.6, no longer below 0.5 (a fist is about 0.9).
  Hysteresis finger_curled{0.60, 0.50};
  /// Curl of the thumb (its two hinge joints): curled above 0.65, no longer below 0.5. An open
  /// hand needs a thumb that is not curled; the thumb's own extension is too variable to demand.
  Hysteresis thumb_curled{0.65, 0.50};
  /// Grab strength (mean curl of index .. little): a fist above 0.75, no longer below 0.65. The
  /// authors' 0.95 on Leap's grab strength is a near-perfect fist; 0.75 on mean curl accepts a
  /// loose one, and per-finger "curled" already rules out a relaxed hand.
  Hysteresis fist{0.75, 0.65};
  /// Thumb tip to index tip, centre to centre (m): pinching below 2.5 cm, released above 4 cm.
  /// Between MRTK's 2 cm (hard to reach with noisy tips: touching tips are 1.2-2 cm apart) and
  /// Ultraleap's 3 cm (which a relaxed hand's thumb can reach); released at Ultraleap's 4 cm so
  /// jitter cannot end a held pinch. A pinch must first be seen open (above `leave`).
  Hysteresis pinch{0.025, 0.040};
  /// A pinch needs the index curled no more than this, so a fist (thumb on the index) is no pinch.
  double pinch_max_index_curl = 0.85;
  /// cos of the angle between the palm normal and down: palm down within 35°, no longer beyond 50°.
  Hysteresis palm_down{std::cos(degrees(35.0)), std::cos(degrees(50.0))};
  /// Palm speed (m/s): still below 0.08, moving above 0.18. Gestures that start from a posture
  /// (rotation, scaling) need a still hand to engage, which keeps waving and reaching out; a
  /// hand held up drifts at 1-3 cm/s, one that is being lowered soon passes 0.08 m/s.
  Hysteresis still{0.08, 0.18};

  // ---- The view ------------------------------------------------------------------------------
  /// Angle between the view direction and the palm: "in the middle of the view" within 12°,
  /// no longer beyond 20° (the central 24°: clearly deliberate, and still comfortable).
  Hysteresis view_centre{degrees(12.0), degrees(20.0)};
  /// radians. "In view" for engaging means this far inside the frustum; leaving means outside it.
  double view_margin = degrees(3.0);

  // ---- Gestures: common ----------------------------------------------------------------------
  /// s. After a gesture ends nothing engages for this long, so the motion that ends one (opening
  /// the hand, dropping it) cannot start the next.
  double refractory = 0.3;
  /// Changes smaller than these produce no Update event: m, radians, and relative scale. Each
  /// update costs the front end an undo and a re-apply.
  double min_translation_change = 1e-4;
  double min_rotation_change = 1e-3;
  double min_scale_change = 1e-3;

  // ---- Finger-drag (translation) -------------------------------------------------------------
  bool enable_drag = true;
  /// The paper drags with the right index; a left-handed user sets Left.
  Side drag_hand = Side::Right;
  /// s the pointing pose must hold before the drag engages: long enough to skip the index
  /// passing through "extended" while a hand opens or closes (about 0.1 s), short enough to feel
  /// immediate.
  double drag_dwell = 0.25;
  /// Translation = drag_gain x index-tip displacement. The authors used 5 on Leap units; in
  /// metres in VR the natural gain is 1: the selection moves as far as the finger.
  double drag_gain = 1.0;
  /// The index tip must be in the field of view to engage (pointing at something unseen is not
  /// a drag). Ignored when the frame has no valid view.
  bool drag_requires_view = true;

  // ---- Handling rotation ---------------------------------------------------------------------
  bool enable_rotation = true;
  /// s the rotation pose must hold before the rotation engages.
  double rotation_dwell = 0.3;
  /// min over both hands of cos(angle between the palm normal and the direction to the other
  /// palm): facing within 40°, no longer beyond 60°.
  Hysteresis palms_facing{std::cos(degrees(40.0)), std::cos(degrees(60.0))};
  /// m. Palm-to-palm distance to engage: closer is a clap, farther is arms spread wide.
  double rotation_min_distance = 0.10;
  double rotation_max_distance = 0.90;

  // ---- Scaling -------------------------------------------------------------------------------
  bool enable_scaling = true;
  /// s. Longer than the others: an open hand held still in front of the eyes also happens when
  /// a wave ends or a hand pauses before it drops, and 0.7 s outlasts those pauses; the pose is
  /// held on for the scaling anyway.
  double scale_dwell = 0.7;
  /// Scale factor per second: x1.4 per second with an open hand, /1.4 with a fist. The authors'
  /// 5 % per frame is x80 per second at 90 Hz; at 1.4/s a 0.25 s reaction overshoots by 9 %.
  double scale_rate = 1.4;
  /// The factor is kept in [scale_min, scale_max].
  double scale_min = 0.05;
  double scale_max = 20.0;
  /// m. The palm must be this far from the eyes to engage: an outstretched hand, not a hand
  /// being looked at closely or resting in the lap.
  double scale_min_distance = 0.20;
  double scale_max_distance = 0.80;
  /// The hand must be raised to engage: its direction (wrist to middle knuckle) at least 20°
  /// above the horizontal (no longer below 10°). A hand held up in the middle of the view points
  /// up; a hand resting flat on a desk, or a fist on it, that the user happens to look at does not.
  Hysteresis hand_raised{std::sin(degrees(20.0)), std::sin(degrees(10.0))};
  /// `scale s selection` instead of the paper's whole model.
  bool scale_selection = false;

  // ---- Hand-swipe (level change) -------------------------------------------------------------
  bool enable_swipe = true;
  /// s the open, palm-down pose must have held when the stroke starts (a hand that opens on the
  /// way up, as a reach lifting off a desk does, is not swiping).
  double swipe_pose_dwell = 0.10;
  /// Vertical palm speed (m/s): a stroke starts above 0.35 and swipes when it passes 1.0; it
  /// ends below 0.35. Lowering a hand onto a desk peaks around 0.5 m/s, a swipe at 1.2-2.5 m/s.
  Hysteresis swipe_speed{1.0, 0.35};
  /// m of vertical travel since the stroke started, at the moment of swiping.
  double swipe_min_travel = 0.08;
  /// The vertical speed must be this many times the horizontal one (waving is horizontal).
  double swipe_dominance = 1.5;
  /// s. A stroke opposite to the last swipe, this soon after it, is the hand returning.
  double swipe_return_window = 1.0;
  /// Down = `next level` (down the part hierarchy, to finer parts), up = `previous level`.
  bool swipe_down_is_next = true;
  /// The palm must be in the field of view (ignored when the frame has no valid view).
  bool swipe_requires_view = true;
  /// m. The stroke must start no lower than this below the eyes: swipes are made in front of the
  /// chest and face, while a hand resting flat on a desk (0.45-0.5 m below a seated user's eyes)
  /// and lifted off it briskly is open, palm down and moving up too. Ignored without a view.
  double swipe_max_below_eyes = 0.42;

  // ---- Pinch (select) ------------------------------------------------------------------------
  bool enable_select = true;
  /// s a pinch must hold, with the other hand not pinching, before it says "select". Two
  /// pinches closer together than this are a stretch, not a select.
  double select_dwell = 0.12;

  // ---- Two-hand stretch (non-uniform scaling along the axis between the hands) ---------------
  bool enable_stretch = true;
  /// s both hands must pinch before the stretch engages.
  double stretch_dwell = 0.15;
  /// m between the pinch points to engage (the factor is a ratio of that distance).
  double stretch_min_distance = 0.08;
  /// The factor is kept in [stretch_min, stretch_max].
  double stretch_min = 0.05;
  double stretch_max = 20.0;
  /// Stretch the selection (true) or the whole model.
  bool stretch_selection = true;

  // ---- Scene grab (moving, turning and scaling the whole scene with both fists) --------------
  bool enable_grab = true;
  /// s both fists must be held, still, before the grab engages: longer than the other two-hand
  /// gestures, so that hands closing to end a rotation and then dropping start nothing.
  double grab_dwell = 0.45;
  /// m between the palms to engage (the scale is a ratio of that distance).
  double grab_min_distance = 0.12;
  /// The scene's scale factor is clamped to this range per grab (repeat for more).
  double grab_scale_min = 0.2;
  double grab_scale_max = 5.0;
};

}  // namespace semcage::gestures
