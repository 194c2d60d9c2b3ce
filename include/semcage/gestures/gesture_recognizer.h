#pragma once
// The hand-gesture recogniser of Scalas et al. 2020 (§4.4, Table 1), on XR_EXT_hand_tracking
// joints (gestures/hand.h), producing the edit commands of the command language
// (core/command.h), so gesture edits are undoable and scriptable like every other edit.
//
// Gestures (engage after a dwell -> perform -> disengage; docs/gestures.md has the details):
//   finger-drag  the right index extended, the other fingers curled, its tip in view
//                -> translate d, d = the index tip's displacement since engage (x drag_gain)
//                ends when the hand leaves the pose (opens)
//   rotation     both hands open, palms facing each other, still
//                -> rotate a_s a_e: the palm-to-palm axis at engage, and now
//                ends when a hand closes or the palms stop facing; repeat for large rotations
//   scaling      one hand raised and still in the middle of the view, open or a fist
//                -> scale s: s grows (open) or shrinks (fist) by scale_rate per second
//                ends when the hand leaves the field of view
//   swipe        one open hand, palm down, held, then moved up or down briskly
//                -> next level (down) / previous level (up), once per stroke
//   select       a pinch (thumb and index tips together), the other hand not pinching
//                -> select (the hovered target), once per pinch
//   stretch      both hands pinching
//                -> stretch s ax ay az selection: the axis between the pinches at engage,
//                s = their distance now / at engage (the pinch points ride on the palms)
//                ends when either pinch opens
//   scene-grab   both hands fists, still, apart: they hold the whole scene (the model's place
//                in the room, not an edit) -> `scene`: it follows the hands' midpoint, turns
//                with them about the vertical and scales with their distance
//                ends when either hand opens
// At most one continuous gesture (drag, rotation, scaling, stretch, grab) is active at a time; swipe
// and select are instantaneous and happen only while none is.
//
// Protocol. update() returns this frame's events, in order:
//   Begin    the gesture engaged: acknowledge it (the earcon). No command yet.
//   Update   `command` is the whole edit *from the gesture's start* (as the desktop editor's
//            drags): a front end that previews undoes the previous Update's edit, if any, and
//            applies this one, so the gesture ends as one command in the history.
//   End      the gesture ended (`reason`). `command` repeats the last Update's (has_command is
//            false when there was none): a previewing front end keeps what it applied; one that
//            does not preview applies this command once. Tracking loss ends a gesture with its
//            last value: no Update is ever emitted on the frame that ends a gesture.
//   Trigger  an instantaneous gesture (swipe, select): acknowledge it and apply `command` once.
// Every command is parse_command-compatible: parse_command(to_string(c)) == c. The spoken or
// typed `stop` maps to stop(): it ends the current gesture like a release (reason Stopped).

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "semcage/core/command.h"
#include "semcage/gestures/gesture_options.h"
#include "semcage/gestures/hand.h"
#include "semcage/gestures/hand_features.h"

namespace semcage::gestures {

/// The gestures listed at the top of this file.
enum class GestureKind : int { FingerDrag, Rotation, Scaling, Swipe, Select, Stretch, SceneGrab };
inline constexpr int kGestureKindCount = 7;
/// "finger-drag", "rotation", "scaling", "swipe", "select", "stretch", "scene-grab".
std::string_view gesture_name(GestureKind g);

/// Where an event stands in its gesture (the protocol above).
enum class GesturePhase : int { Begin, Update, End, Trigger };
/// Why a gesture ended.
enum class EndReason : int {
  None,          ///< not an End event
  Released,      ///< the user left the pose (opened the hand, left the view, ...)
  TrackingLost,  ///< a hand it needs was lost for longer than tracking_grace, or jumped
  Stopped,       ///< stop() (the `stop` command)
  Reset,         ///< reset()
};
/// "none", "released", "tracking lost", "stopped", "reset".
std::string_view end_reason_name(EndReason r);

/// How a scene grab moves the scene, in the tracking space: x -> pivot + translation + scale *
/// rotation * (x - pivot), where pivot is the hands' midpoint at engage.
struct SceneMotion {
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< about the up axis only
  double scale = 1.0;
  /// Where the motion takes the tracking-space point x.
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const {
    return pivot + translation + scale * (rotation * (x - pivot));
  }
};

/// One event of update(), stop() or reset() (the protocol above).
struct GestureEvent {
  GestureKind gesture = GestureKind::FingerDrag;
  GesturePhase phase = GesturePhase::Begin;
  Side hand = Side::Right;  ///< the hand that made it (Right for two-hand gestures)
  bool two_handed = false;
  EndReason reason = EndReason::None;
  double t = 0.0;            ///< s, the frame time
  bool has_command = false;  ///< Update and Trigger always; End when an Update came before (not scene-grab)
  Command command;
  /// scene-grab: Update and End carry the motion since engage (has_command stays false: the
  /// scene's place is not an edit of the model).
  SceneMotion scene;

  /// Begin and Trigger: the moment to play the acknowledgement earcon.
  bool acknowledge() const { return phase == GesturePhase::Begin || phase == GesturePhase::Trigger; }
};

/// One line for logs and tests: "1.234 begin finger-drag right", "2.5 update rotation both:
/// rotate ...", "3 end scaling left (released): scale 1.4".
std::string describe(const GestureEvent& e);

/// The recogniser: feed it every frame; it keeps the filters and states of both hands. update()
/// never allocates (events go to a fixed buffer; the span is valid until the next call).
class GestureRecognizer {
public:
  /// At most this many events come out of one call.
  static constexpr std::size_t kMaxEvents = 8;

  /// Starts with both hands unseen and no gesture; `options` are copied.
  explicit GestureRecognizer(const GestureOptions& options = {});

  /// The view for the following update(left, right, t) calls (scaling needs it; without a
  /// valid view scaling never engages and the in-view checks of drag and swipe are skipped).
  void set_view(const View& view) { view_ = view; }
  const View& view() const { return view_; }

  /// One frame: both hands at time t (seconds). A frame whose t is not after the previous
  /// one's (or is not finite) is ignored.
  std::span<const GestureEvent> update(const HandFrame& left, const HandFrame& right, double t);
  /// One frame with its view: set_view(frame.view), then update(frame.left, frame.right, frame.t).
  std::span<const GestureEvent> update(const TrackingFrame& frame);

  /// Ends the current gesture, if any (reason Stopped), as the `stop` command asks.
  std::span<const GestureEvent> stop();
  /// Ends the current gesture (reason Reset) and forgets every filter and state.
  std::span<const GestureEvent> reset();

  bool active() const { return active_.on; }                     ///< a continuous gesture is engaged
  GestureKind active_gesture() const { return active_.kind; }    ///< meaningful when active()
  Side active_hand() const { return active_.hand; }              ///< meaningful when active()
  bool active_two_handed() const { return active_.two_handed; }  ///< meaningful when active()
  /// Hand s's features and its tracker (filters, hysteresis states) as of the last frame.
  const HandFeatures& hand(Side s) const { return trackers_[static_cast<std::size_t>(s)].features(); }
  const HandTracker& tracker(Side s) const { return trackers_[static_cast<std::size_t>(s)]; }
  const GestureOptions& options() const { return o_; }
  double time() const { return t_; }  ///< the last frame's t
  /// min over both hands of cos(palm normal, direction to the other palm): 1 facing, -1 away; last known.
  double palms_facing() const { return facing_value_; }

private:
  struct Candidate {
    bool armed = false;    ///< its condition was seen false since it last engaged
    bool holding = false;  ///< its condition holds, unblocked, since `since`
    double since = 0.0;
    /// The gesture's starting quantity (drag: index tip; rotation, stretch: the vector between
    /// the hands) summed over the second half of the dwell: its mean is the start, with a
    /// quarter of one frame's jitter at 90 Hz.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    void accumulate(const Eigen::Vector3d& v, double t, double dwell) {
      if (holding && t - since >= 0.5 * dwell) {
        sum += v;
        ++count;
      }
    }
    Eigen::Vector3d mean(const Eigen::Vector3d& fallback) const {
      return count > 0 ? Eigen::Vector3d(sum / count) : fallback;
    }
  };
  struct Active {
    bool on = false;
    GestureKind kind = GestureKind::FingerDrag;
    Side hand = Side::Right;
    bool two_handed = false;
    double last_ok = 0.0;                             ///< s, the last frame its hands and joints were usable
    Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< drag: tip; rotation: a_s; stretch: axis
    Eigen::Vector3d last = Eigen::Vector3d::Zero();   ///< drag: d; rotation: a_e
    double d0 = 1.0;                                  ///< stretch: pinch distance at engage
    /// stretch: each pinch point in its palm's frame at engage (left, right)
    std::array<Eigen::Vector3d, 2> local{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    double log_s = 0.0;       ///< scaling: log of the factor
    double last_value = 1.0;  ///< scaling, stretch: the last emitted factor
    SceneMotion scene;        ///< scene-grab: the last emitted
    bool has_command = false;
    Command command;  ///< the last emitted
  };
  struct SwipeState {
    bool pose = false;
    double pose_since = 0.0;
    int dir = 0;                ///< +1 up, -1 down, 0 no stroke
    double start_height = 0.0;  ///< m along up, at the stroke's start
    double start_t = 0.0;       ///< s, the stroke's start
    bool fired = false;
  };

  void emit(GesturePhase phase, EndReason reason, bool has_command, const Command& c);
  void trigger(GestureKind g, Side hand, const Command& c);
  void begin(GestureKind g, Side hand, bool two_handed);
  void end(EndReason reason);
  void update_command(const Command& c);
  void update_scene(const SceneMotion& m);
  void continue_active(double dt);
  bool hold_or_lose(bool ok);
  void engage();
  void discrete();
  bool blocked() const { return active_.on || t_ < refractory_until_; }
  bool step(Candidate& c, bool condition, bool observed, double dwell, bool unknown);
  const HandFeatures& H(Side s) const { return hand(s); }

  GestureOptions o_;
  View view_;
  std::array<HandTracker, 2> trackers_;
  bool started_ = false;
  double t_ = 0.0;
  double refractory_until_ = -1e300;
  bool facing_ = false;
  double facing_value_ = -1.0;
  std::array<bool, 2> centre_{};
  Candidate drag_, rotation_, stretch_, grab_;
  bool grab_after_rotation_ = false;  ///< a rotation ended with closing hands: no grab until one opens
  std::array<Candidate, 2> scale_{};
  std::array<SwipeState, 2> swipe_{};
  double last_swipe_t_ = -1e300;
  int last_swipe_dir_ = 0;
  std::array<bool, 2> pinch_consumed_{};
  Active active_;
  std::array<GestureEvent, kMaxEvents> events_{};
  std::size_t n_events_ = 0;
};

}  // namespace semcage::gestures
