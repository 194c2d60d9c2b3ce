// The gestures of Scalas et al., "A first step towards cage-based deformation in Virtual
// Reality", STAG 2020 (§4.4, Table 1), recognised from XR_EXT_hand_tracking joints, plus a pinch
// select and a two-hand stretch. Joints are filtered with the 1€ filter (Casiez, Roussel, Vogel,
// CHI 2012) in HandTracker; every state here switches with hysteresis and every gesture engages
// after a dwell, only once its pose has been seen absent since it last engaged (a pose held
// through a gesture's end, or a hand that arrives already in the pose, starts nothing).

#include "semcage/gestures/gesture_recognizer.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>

namespace semcage::gestures {
namespace {

constexpr std::size_t L = 0, R = 1;

double angle_of(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Command translate_command(const Eigen::Vector3d& d) {
  Command c;
  c.kind = CommandKind::Translate;
  c.a = d;
  return c;
}

}  // namespace

std::string_view gesture_name(GestureKind g) {
  switch (g) {
    case GestureKind::FingerDrag:
      return "finger-drag";
    case GestureKind::Rotation:
      return "rotation";
    case GestureKind::Scaling:
      return "scaling";
    case GestureKind::Swipe:
      return "swipe";
    case GestureKind::Select:
      return "select";
    case GestureKind::Stretch:
      return "stretch";
    case GestureKind::SceneGrab:
      return "scene-grab";
  }
  return "gesture?";
}

std::string_view end_reason_name(EndReason r) {
  switch (r) {
    case EndReason::None:
      return "none";
    case EndReason::Released:
      return "released";
    case EndReason::TrackingLost:
      return "tracking lost";
    case EndReason::Stopped:
      return "stopped";
    case EndReason::Reset:
      return "reset";
  }
  return "reason?";
}

std::string describe(const GestureEvent& e) {
  static const char* phases[] = {"begin", "update", "end", "trigger"};
  char t[32];
  std::snprintf(t, sizeof t, "%.4f", e.t);
  std::string s = std::string(t) + " " + phases[static_cast<int>(e.phase)] + " " +
                  std::string(gesture_name(e.gesture)) + " " +
                  (e.two_handed           ? "both"
                   : e.hand == Side::Left ? "left"
                                          : "right");
  if (e.phase == GesturePhase::End) s += " (" + std::string(end_reason_name(e.reason)) + ")";
  if (e.has_command) s += ": " + to_string(e.command);
  if (e.gesture == GestureKind::SceneGrab && e.phase != GesturePhase::Begin) {
    const Eigen::AngleAxisd turn(e.scene.rotation);
    char m[128];
    std::snprintf(
        m, sizeof m, ": scene moved %.4f %.4f %.4f, turned %.2f deg, scaled %.4f", e.scene.translation.x(),
        e.scene.translation.y(), e.scene.translation.z(),
        turn.angle() * 180.0 / 3.14159265358979 * (turn.axis().dot(Eigen::Vector3d::UnitY()) < 0 ? -1.0 : 1.0),
        e.scene.scale);
    s += m;
  }
  return s;
}

GestureRecognizer::GestureRecognizer(const GestureOptions& options)
    : o_(options), trackers_{HandTracker(Side::Left, options), HandTracker(Side::Right, options)} {}

void GestureRecognizer::emit(GesturePhase phase, EndReason reason, bool has_command, const Command& c) {
  assert(n_events_ < kMaxEvents);
  if (n_events_ >= kMaxEvents) return;
  GestureEvent& e = events_[n_events_++];
  e.gesture = active_.kind;
  e.phase = phase;
  e.hand = active_.hand;
  e.two_handed = active_.two_handed;
  e.reason = reason;
  e.t = t_;
  e.has_command = has_command;
  e.command = c;
  e.scene = active_.scene;
}

void GestureRecognizer::trigger(GestureKind g, Side hand, const Command& c) {
  assert(n_events_ < kMaxEvents);
  if (n_events_ >= kMaxEvents) return;
  GestureEvent& e = events_[n_events_++];
  e.gesture = g;
  e.phase = GesturePhase::Trigger;
  e.hand = hand;
  e.two_handed = false;
  e.reason = EndReason::None;
  e.t = t_;
  e.has_command = true;
  e.command = c;
  e.scene = SceneMotion{};
}

void GestureRecognizer::begin(GestureKind g, Side hand, bool two_handed) {
  active_.on = true;
  active_.kind = g;
  active_.hand = hand;
  active_.two_handed = two_handed;
  active_.last_ok = t_;
  active_.has_command = false;
  active_.command = Command{};
  active_.log_s = 0.0;
  active_.last_value = 1.0;
  active_.scene = SceneMotion{};
  // A pinch that overlaps a gesture never becomes a select.
  pinch_consumed_[L] = pinch_consumed_[L] || H(Side::Left).pinching;
  pinch_consumed_[R] = pinch_consumed_[R] || H(Side::Right).pinching;
  emit(GesturePhase::Begin, EndReason::None, false, active_.command);
}

void GestureRecognizer::end(EndReason reason) {
  if (!active_.on) return;
  emit(GesturePhase::End, reason, active_.has_command, active_.command);
  active_.on = false;
  // A rotation ends with the hands closing, and large rotations ratchet: close, reopen, turn
  // again. Those fists are not a scene grab; one must open first.
  if (active_.kind == GestureKind::Rotation) {
    grab_.armed = false;
    grab_after_rotation_ = true;
  }
  refractory_until_ = t_ + o_.refractory;
  pinch_consumed_[L] = pinch_consumed_[L] || H(Side::Left).pinching;
  pinch_consumed_[R] = pinch_consumed_[R] || H(Side::Right).pinching;
}

void GestureRecognizer::update_command(const Command& c) {
  active_.command = c;
  active_.has_command = true;
  emit(GesturePhase::Update, EndReason::None, true, c);
}

void GestureRecognizer::update_scene(const SceneMotion& m) {
  active_.scene = m;
  emit(GesturePhase::Update, EndReason::None, false, active_.command);
}

std::span<const GestureEvent> GestureRecognizer::update(const TrackingFrame& frame) {
  set_view(frame.view);
  return update(frame.left, frame.right, frame.t);
}

std::span<const GestureEvent> GestureRecognizer::stop() {
  n_events_ = 0;
  end(EndReason::Stopped);
  return {events_.data(), n_events_};
}

std::span<const GestureEvent> GestureRecognizer::reset() {
  n_events_ = 0;
  end(EndReason::Reset);
  for (HandTracker& h : trackers_) h.reset();
  started_ = false;
  refractory_until_ = -1e300;
  facing_ = false;
  centre_ = {};
  drag_ = rotation_ = stretch_ = grab_ = Candidate{};
  grab_after_rotation_ = false;
  scale_ = {};
  swipe_ = {};
  last_swipe_t_ = -1e300;
  last_swipe_dir_ = 0;
  pinch_consumed_ = {};
  return {events_.data(), n_events_};
}

std::span<const GestureEvent> GestureRecognizer::update(const HandFrame& left, const HandFrame& right, double t) {
  n_events_ = 0;
  if (!std::isfinite(t) || (started_ && !(t > t_))) return {events_.data(), 0};
  const double dt = started_ ? t - t_ : 0.0;
  started_ = true;
  t_ = t;
  const HandFeatures& l = trackers_[L].update(left, t);
  const HandFeatures& r = trackers_[R].update(right, t);

  // Two-hand and view states, with hysteresis; they hold while what they need is unknown.
  if (l.present && r.present && l.palm_known && r.palm_known) {
    const Eigen::Vector3d u = r.palm_position - l.palm_position;
    const double d = u.norm();
    if (d > 1e-6) {
      facing_value_ = std::min(l.palm_normal.dot(u / d), -r.palm_normal.dot(u / d));
      facing_ = o_.palms_facing.above(facing_, facing_value_);
    }
  } else if (!l.present || !r.present) {
    facing_ = false;
  }
  for (std::size_t h = 0; h < 2; ++h) {
    const HandFeatures& f = trackers_[h].features();
    if (!view_.valid || !f.present)
      centre_[h] = false;
    else if (f.palm_known)
      centre_[h] = o_.view_centre.below(centre_[h], view_.angle_from_centre(f.palm_position));
  }

  if (active_.on) continue_active(dt);
  engage();
  discrete();
  return {events_.data(), n_events_};
}

// A gesture's hands or joints are missing: hold it (no updates) within tracking_grace of the
// last good frame, end it after. Returns true when the caller must not go on this frame.
bool GestureRecognizer::hold_or_lose(bool ok) {
  if (ok) {
    active_.last_ok = t_;
    return false;
  }
  if (t_ - active_.last_ok > o_.tracking_grace) end(EndReason::TrackingLost);
  return true;
}

void GestureRecognizer::continue_active(double dt) {
  const HandFeatures& l = H(Side::Left);
  const HandFeatures& r = H(Side::Right);
  switch (active_.kind) {
    case GestureKind::FingerDrag: {
      const HandFeatures& h = H(active_.hand);
      if (h.discontinuity) return end(EndReason::TrackingLost);
      if (hold_or_lose(h.present && h.index_tip_known)) return;
      if (!h.pointing) return end(EndReason::Released);
      if (!h.pointing_firm) return;  // forming or dissolving: hold
      const Eigen::Vector3d d = o_.drag_gain * (h.index_tip - active_.start);
      if ((d - active_.last).norm() >= o_.min_translation_change) {
        active_.last = d;
        update_command(translate_command(d));
      }
      return;
    }
    case GestureKind::Rotation: {
      if (l.discontinuity || r.discontinuity) return end(EndReason::TrackingLost);
      if (hold_or_lose(l.present && r.present && l.palm_known && r.palm_known)) return;
      if (!l.open || !r.open || !facing_) return end(EndReason::Released);
      if (!l.open_firm || !r.open_firm || facing_value_ < o_.palms_facing.enter) return;
      const Eigen::Vector3d u = r.palm_position - l.palm_position;
      if (!(u.norm() > 1e-6)) return;
      const Eigen::Vector3d a_e = u.normalized();
      if (angle_of(a_e, active_.last) >= o_.min_rotation_change) {
        active_.last = a_e;
        Command c;
        c.kind = CommandKind::Rotate;
        c.a = active_.start;
        c.b = a_e;
        update_command(c);
      }
      return;
    }
    case GestureKind::Scaling: {
      const HandFeatures& h = H(active_.hand);
      if (h.discontinuity) return end(EndReason::TrackingLost);
      // The rate runs on through a blink: on the hand's return, the time since it was last seen
      // counts (the user held the pose); a hand that does not return ends where it was lost.
      const double since_ok = t_ - active_.last_ok;
      if (hold_or_lose(h.present && h.palm_known)) return;
      if (!view_.valid || !view_.contains(h.palm_position)) return end(EndReason::Released);
      dt = since_ok;
      const double rate = std::log(std::max(o_.scale_rate, 1.0));
      if (h.open)
        active_.log_s += rate * dt;
      else if (h.fist)
        active_.log_s -= rate * dt;
      active_.log_s = std::clamp(active_.log_s, std::log(o_.scale_min), std::log(o_.scale_max));
      const double s = std::exp(active_.log_s);
      if (std::abs(s / active_.last_value - 1.0) >= o_.min_scale_change) {
        active_.last_value = s;
        Command c;
        c.kind = CommandKind::Scale;
        c.value = s;
        c.target = o_.scale_selection ? Target::Selection : Target::Model;
        update_command(c);
      }
      return;
    }
    case GestureKind::Stretch: {
      if (l.discontinuity || r.discontinuity) return end(EndReason::TrackingLost);
      if (hold_or_lose(l.present && r.present && l.palm_known && r.palm_known)) return;
      if (!l.pinching || !r.pinching) return end(EndReason::Released);
      // The pinch points ride on the palms from where they were at engage: the hands' motion
      // stretches, the fingers' does not (parting a pinch to release it moves its midpoint by a
      // centimetre or more, a few per cent of the distance).
      const Eigen::Vector3d pl = l.palm_position + l.palm_orientation * active_.local[L];
      const Eigen::Vector3d pr = r.palm_position + r.palm_orientation * active_.local[R];
      const double d = (pr - pl).norm();
      const double s = std::clamp(d / active_.d0, o_.stretch_min, o_.stretch_max);
      if (std::abs(s / active_.last_value - 1.0) >= o_.min_scale_change) {
        active_.last_value = s;
        Command c;
        c.kind = CommandKind::Stretch;
        c.value = s;
        c.a = active_.start;
        c.target = o_.stretch_selection ? Target::Selection : Target::Model;
        update_command(c);
      }
      return;
    }
    case GestureKind::SceneGrab: {
      if (l.discontinuity || r.discontinuity) return end(EndReason::TrackingLost);
      if (hold_or_lose(l.present && r.present && l.palm_known && r.palm_known)) return;
      if (!l.fist || !r.fist) return end(EndReason::Released);
      const Eigen::Vector3d up = o_.up.normalized();
      const Eigen::Vector3d u = r.palm_position - l.palm_position, m = 0.5 * (l.palm_position + r.palm_position);
      // The turn about the vertical between the hands' horizontal directions at engage and now.
      const Eigen::Vector3d h0 = active_.start - active_.start.dot(up) * up, h1 = u - u.dot(up) * up;
      double yaw = 0.0;
      if (h0.norm() > 1e-3 && h1.norm() > 1e-3) yaw = std::atan2(up.dot(h0.cross(h1)), h0.dot(h1));
      SceneMotion motion;
      motion.pivot = active_.local[L];
      motion.translation = m - active_.local[L];
      motion.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, up));
      motion.scale = std::clamp(u.norm() / active_.d0, o_.grab_scale_min, o_.grab_scale_max);
      const SceneMotion& last = active_.scene;
      if ((motion.translation - last.translation).norm() >= o_.min_translation_change ||
          motion.rotation.angularDistance(last.rotation) >= o_.min_rotation_change ||
          std::abs(motion.scale / last.scale - 1.0) >= o_.min_scale_change)
        update_scene(motion);
      return;
    }
    case GestureKind::Swipe:
    case GestureKind::Select:
      active_.on = false;  // never continuous
      return;
  }
}

// Advances one candidate: arms it when its condition is seen false, times its dwell while it
// holds and nothing blocks it. Returns true when it may engage now.
bool GestureRecognizer::step(Candidate& c, bool condition, bool observed, double dwell, bool unknown) {
  if (unknown) return false;  // a hand it needs blinked out: neither advance nor reset its dwell
  if (!condition) {
    if (observed) c.armed = true;
    c.holding = false;
    return false;
  }
  if (!c.armed || blocked()) {
    c.holding = false;
    return false;
  }
  if (!c.holding) {
    c.holding = true;
    c.since = t_;
    c.sum.setZero();
    c.count = 0;
  }
  return t_ - c.since >= dwell;
}

void GestureRecognizer::engage() {
  const HandFeatures& l = H(Side::Left);
  const HandFeatures& r = H(Side::Right);
  const bool both = l.present && r.present;
  // A hand lost for no longer than tracking_grace "blinked": conditions that need it are unknown.
  const std::array<bool, 2> blink{!l.present && l.lost_for <= o_.tracking_grace,
                                  !r.present && r.lost_for <= o_.tracking_grace};
  const bool blink_both = (blink[L] || blink[R]) && (l.present || blink[L]) && (r.present || blink[R]);

  // Stretch: both hands pinching, far enough apart.
  bool stretch = false;
  if (o_.enable_stretch && both && l.pinching && r.pinching && l.pinch_known && r.pinch_known)
    stretch = (r.pinch_point - l.pinch_point).norm() >= o_.stretch_min_distance;
  const bool go_stretch = step(stretch_, stretch, both, o_.stretch_dwell, blink_both);
  if (stretch) stretch_.accumulate(r.pinch_point - l.pinch_point, t_, o_.stretch_dwell);

  // Rotation: both open, palms facing, at a sensible distance, both still.
  bool rotation = false;
  if (o_.enable_rotation && both && l.open && r.open && facing_ && l.still && r.still && l.palm_known && r.palm_known) {
    const double d = (r.palm_position - l.palm_position).norm();
    rotation = d >= o_.rotation_min_distance && d <= o_.rotation_max_distance;
  }
  const bool go_rotation = step(rotation_, rotation, both, o_.rotation_dwell, blink_both);
  if (rotation) rotation_.accumulate(r.palm_position - l.palm_position, t_, o_.rotation_dwell);

  // Scene grab: both fists, both still, apart.
  if (l.open || r.open || !both) grab_after_rotation_ = false;  // a hand opened (or left): fists start afresh
  bool grab = false;
  if (o_.enable_grab && !grab_after_rotation_ && both && l.fist && r.fist && l.still && r.still && l.palm_known &&
      r.palm_known)
    grab = (r.palm_position - l.palm_position).norm() >= o_.grab_min_distance;
  const bool go_grab = step(grab_, grab, both && !grab_after_rotation_, o_.grab_dwell, blink_both);
  if (grab) grab_.accumulate(r.palm_position - l.palm_position, t_, o_.grab_dwell);

  // Finger-drag: the drag hand pointing, its index tip in view.
  const HandFeatures& dh = H(o_.drag_hand);
  const bool drag = o_.enable_drag && dh.present && dh.pointing && dh.index_tip_known &&
                    (!o_.drag_requires_view || !view_.valid || view_.contains(dh.index_tip, o_.view_margin));
  const bool go_drag = step(drag_, drag, dh.present, o_.drag_dwell, blink[static_cast<std::size_t>(o_.drag_hand)]);
  if (drag) drag_.accumulate(dh.index_tip, t_, o_.drag_dwell);

  // Scaling: exactly one hand in the middle of the view, raised, still, open or a fist, at arm's
  // length.
  std::array<bool, 2> go_scale{};
  for (std::size_t h = 0; h < 2; ++h) {
    const HandFeatures& f = trackers_[h].features();
    const HandFeatures& other = trackers_[1 - h].features();
    bool scale = false;
    // The hand must stay within view_centre.enter all through the dwell (centre_ alone, with its
    // hysteresis, would accept a hand that passed through the centre and paused beside it).
    if (o_.enable_scaling && view_.valid && f.present && f.palm_known && (f.open || f.fist) && centre_[h] &&
        view_.angle_from_centre(f.palm_position) <= o_.view_centre.enter && f.still && f.raised &&
        !(other.present && centre_[1 - h]) && !(f.fist && other.present && other.fist)) {
      const double d = (f.palm_position - view_.position).norm();
      scale =
          d >= o_.scale_min_distance && d <= o_.scale_max_distance && view_.contains(f.palm_position, o_.view_margin);
    }
    go_scale[h] = step(scale_[h], scale, f.present, o_.scale_dwell, blink[h]);
  }

  if (active_.on) return;
  if (go_stretch) {
    begin(GestureKind::Stretch, Side::Right, true);
    const Eigen::Vector3d u = stretch_.mean(r.pinch_point - l.pinch_point);
    active_.start = u.normalized();
    active_.d0 = u.norm();
    // The pinch points in their palms' frames, placed so that their distance is the mean's.
    const Eigen::Vector3d c = 0.5 * (l.pinch_point + r.pinch_point);
    active_.local[L] = l.palm_orientation.conjugate() * (c - 0.5 * u - l.palm_position);
    active_.local[R] = r.palm_orientation.conjugate() * (c + 0.5 * u - r.palm_position);
    stretch_.armed = false;
  } else if (go_grab) {
    begin(GestureKind::SceneGrab, Side::Right, true);
    const Eigen::Vector3d u = grab_.mean(r.palm_position - l.palm_position);
    active_.start = u;
    active_.d0 = u.norm();
    active_.local[L] = 0.5 * (l.palm_position + r.palm_position);  // the pivot: the hands' midpoint now
    grab_.armed = false;
  } else if (go_rotation) {
    begin(GestureKind::Rotation, Side::Right, true);
    active_.start = active_.last = rotation_.mean(r.palm_position - l.palm_position).normalized();
    rotation_.armed = false;
  } else if (go_drag) {
    begin(GestureKind::FingerDrag, o_.drag_hand, false);
    active_.start = drag_.mean(dh.index_tip);
    active_.last.setZero();
    drag_.armed = false;
  } else if (go_scale[R] || go_scale[L]) {
    const std::size_t h = go_scale[R] ? R : L;
    begin(GestureKind::Scaling, static_cast<Side>(h), false);
    scale_[h].armed = false;
  } else {
    return;
  }
  // The others lose their dwell: they must hold again after this gesture.
  for (Candidate* c : {&stretch_, &rotation_, &grab_, &drag_, &scale_[L], &scale_[R]}) c->holding = false;
}

void GestureRecognizer::discrete() {
  const Eigen::Vector3d up = o_.up.normalized();
  for (std::size_t h = 0; h < 2; ++h) {
    const HandFeatures& f = trackers_[h].features();
    const HandFeatures& other = trackers_[1 - h].features();

    // Swipe: strokes of vertical palm speed; one swipe per stroke.
    SwipeState& s = swipe_[h];
    if (!f.present && f.lost_for <= o_.tracking_grace) {
      // Blinked out: the stroke holds.
    } else if (!f.present || !f.palm_known || f.discontinuity) {
      s = SwipeState{};
    } else {
      const bool pose = f.open && f.palm_down;
      const bool seen = !o_.swipe_requires_view || !view_.valid || view_.contains(f.palm_position);
      if (pose && !s.pose) s.pose_since = t_;
      s.pose = pose;
      const double vy = f.palm_velocity.dot(up);
      const double vh = (f.palm_velocity - vy * up).norm();
      const int dir = vy > 0.0 ? 1 : -1;
      if (s.dir != 0 && (std::abs(vy) < o_.swipe_speed.leave || dir != s.dir)) s.dir = 0;
      if (s.dir == 0 && std::abs(vy) >= o_.swipe_speed.leave) {
        s.dir = dir;
        s.start_height = f.palm_position.dot(up);
        s.start_t = t_;
        s.fired = false;
      }
      const bool returning = s.dir == -last_swipe_dir_ && t_ - last_swipe_t_ < o_.swipe_return_window;
      const bool high_enough = !view_.valid || s.start_height >= view_.position.dot(up) - o_.swipe_max_below_eyes;
      // The pose must have been held for its dwell before the stroke began: a hand that opens on
      // the way (a reach lifting off a desk) is not swiping.
      if (o_.enable_swipe && s.dir != 0 && !s.fired && pose && seen &&
          s.start_t - s.pose_since >= o_.swipe_pose_dwell && std::abs(vy) >= o_.swipe_speed.enter &&
          std::abs(vy) >= o_.swipe_dominance * vh &&
          std::abs(f.palm_position.dot(up) - s.start_height) >= o_.swipe_min_travel && high_enough && !returning &&
          !blocked()) {
        s.fired = true;
        last_swipe_t_ = t_;
        last_swipe_dir_ = s.dir;
        refractory_until_ = t_ + o_.refractory;
        Command c;
        c.kind = (s.dir < 0) == o_.swipe_down_is_next ? CommandKind::NextLevel : CommandKind::PreviousLevel;
        trigger(GestureKind::Swipe, static_cast<Side>(h), c);
      }
      // A stroke that swiped, or that began against a recent swipe, stays spent until it ends.
      if (returning && s.dir != 0) s.fired = true;
    }

    // Select: one pinch, held for select_dwell while the other hand does not pinch.
    if (!f.pinching) pinch_consumed_[h] = false;
    // Pinches that overlap each other (a stretch, or its release) or a gesture never select.
    if (f.pinching && (active_.on || other.pinching)) pinch_consumed_[h] = true;
    if (o_.enable_select && f.present && f.pinching && !pinch_consumed_[h] && !other.pinching &&
        t_ - f.pinch_since >= o_.select_dwell && !blocked()) {
      pinch_consumed_[h] = true;
      Command c;
      c.kind = CommandKind::Select;
      c.target = Target::Hovered;
      trigger(GestureKind::Select, static_cast<Side>(h), c);
    }
  }
}

}  // namespace semcage::gestures
