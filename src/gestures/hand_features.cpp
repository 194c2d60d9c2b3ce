// Hand shape features with hysteresis, on joints filtered by the 1€ filter (G. Casiez,
// N. Roussel, D. Vogel, CHI 2012). See hand_features.h for the definitions.

#include "semcage/gestures/hand_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace semcage::gestures {
namespace {

constexpr double kFingerFullFlexion = 250.0 * std::numbers::pi / 180.0;
constexpr double kThumbFullFlexion = 120.0 * std::numbers::pi / 180.0;

// Unsigned angle between two vectors, robust near 0 and pi (atan2 of |a x b| and a . b).
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

bool finite(const Eigen::Vector3d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

constexpr std::size_t at(HandJoint j) { return static_cast<std::size_t>(j); }

// The filtered joints as the feature steps read them: a position is meaningful where ok().
struct Joints {
  const std::array<Eigen::Vector3d, kJointCount>& x;  ///< m, world, XR order
  const std::array<bool, kJointCount>& usable;        ///< one entry per joint
  bool ok(HandJoint j) const { return usable[at(j)]; }
  const Eigen::Vector3d& X(HandJoint j) const { return x[at(j)]; }
};

// Palm normal: from positions where they are usable (the palm frame's across and forward
// axes), else from the frame's palm orientation (-Y); nullopt when neither gives one.
std::optional<Eigen::Vector3d> palm_normal(const Joints& J, const HandFrame& frame, const Eigen::Vector3d& across,
                                           bool across_known, bool right) {
  if (across_known && J.ok(HandJoint::Wrist) && J.ok(HandJoint::MiddleProximal)) {
    const Eigen::Vector3d forward = J.X(HandJoint::MiddleProximal) - J.X(HandJoint::Wrist);
    const Eigen::Vector3d n = right ? across.cross(forward) : forward.cross(across);
    if (n.norm() > 1e-9) return n.normalized();
  }
  const JointLocation& P = frame[HandJoint::Palm];
  const double qn = P.orientation.norm();
  if (frame.active && P.orientation_valid() && std::isfinite(qn) && qn > 0.5 && qn < 1.5) {
    const Eigen::Vector3d normal = P.orientation.normalized() * Eigen::Vector3d(0, -1, 0);
    if (finite(normal)) return normal;
  }
  return std::nullopt;
}

// A finger's flexion over its full flexion (hand_features.h), not yet clamped to [0, 1]; its
// joints must all be usable. `across` (unit, little to index knuckle) is used when known.
double finger_flexion(const Joints& J, Finger finger, const Eigen::Vector3d& across, bool across_known, bool right) {
  auto X = [&](int k) -> const Eigen::Vector3d& { return J.X(finger_joint(finger, k)); };
  if (finger == Finger::Thumb) {
    const Eigen::Vector3d m = X(1) - X(0);
    const Eigen::Vector3d b1 = X(2) - X(1);
    const Eigen::Vector3d b2 = X(3) - X(2);
    return (angle_between(m, b1) + angle_between(b1, b2)) / kThumbFullFlexion;
  }
  const Eigen::Vector3d m = X(1) - X(0);
  Eigen::Vector3d b1 = X(2) - X(1);
  const Eigen::Vector3d b2 = X(3) - X(2);
  const Eigen::Vector3d b3 = X(4) - X(3);
  // MCP: remove the sideways spread (the component along the palm's across axis), and
  // count only flexion towards the palm, not a finger bent back on a desk.
  double mcp;
  if (across_known) {
    const Eigen::Vector3d b1p = b1 - b1.dot(across) * across;
    const Eigen::Vector3d axis = right ? across : Eigen::Vector3d(-across);  // flexion axis
    mcp = std::max(0.0, std::atan2(m.cross(b1p).dot(axis), m.dot(b1p)));
  } else {
    mcp = angle_between(m, b1);
  }
  return (mcp + angle_between(b1, b2) + angle_between(b2, b3)) / kFingerFullFlexion;
}

}  // namespace

HandTracker::HandTracker(Side side, const GestureOptions& options) : side_(side) { set_options(options); }

void HandTracker::set_options(const GestureOptions& options) {
  o_ = options;
  for (OneEuroFilter& f : filters_) f.set_parameters(o_.shape_filter);
  anchor_.set_parameters(o_.filter);
  rotation_.set_parameters(o_.rotation_filter);
}

void HandTracker::reset() {
  for (OneEuroFilter& f : filters_) f.reset();
  anchor_.reset();
  rotation_.reset();
  palm_from_wrist_.setZero();
  palm_from_wrist_known_ = false;
  usable_.fill(false);
  ever_present_ = was_present_ = false;
  velocity_started_ = false;
  pinch_armed_ = false;
  f_ = HandFeatures{};
}

void HandTracker::restart_filters() {
  for (OneEuroFilter& f : filters_) f.reset();
  anchor_.reset();
  rotation_.reset();
  usable_.fill(false);
  velocity_started_ = false;
  // States measured on the old track say nothing about the new one.
  for (FingerState& s : f_.fingers) s = FingerState{};
  f_.grab_known = f_.fist = f_.open = f_.pointing = f_.open_firm = f_.pointing_firm = false;
  f_.pinch_known = f_.pinching = false;
  pinch_armed_ = false;
  f_.palm_known = f_.palm_down = f_.still = f_.orientation_known = false;
  f_.direction_known = f_.raised = false;
  f_.index_tip_known = false;
  f_.palm_velocity.setZero();
}

bool HandTracker::sane(const JointLocation& j) const {
  if (!j.position_valid()) return false;
  if (o_.require_tracked && !j.position_tracked()) return false;
  return finite(j.position);
}

const HandFeatures& HandTracker::update(const HandFrame& frame, double t) {
  f_.discontinuity = false;
  // The anchor, the point the hand's motion is measured by: the palm joint, or the wrist carried
  // to where the palm is relative to it. The two are rigidly joined, so when both are there and
  // disagree by more than max_rigid_mismatch one of them is a glitch: take the one nearer to where
  // the anchor should be now.
  const JointLocation& P = frame[HandJoint::Palm];
  const JointLocation& Wr = frame[HandJoint::Wrist];
  const bool palm_sane = frame.active && sane(P);
  const bool wrist_sane = frame.active && sane(Wr) && palm_from_wrist_known_;
  if (!palm_sane && !wrist_sane) {
    f_.present = false;
    f_.lost_for = ever_present_ ? t - last_present_t_ : std::numeric_limits<double>::infinity();
    was_present_ = false;
    for (std::size_t j = 0; j < usable_.size(); ++j) usable_[j] = usable_[j] && t - last_valid_[j] <= o_.joint_hold;
    last_t_ = t;
    return f_;
  }
  const Eigen::Vector3d anchor = choose_anchor(frame, palm_sane, t);
  continue_track(anchor, t);
  filter_joints(frame, anchor, t);
  compute_features(frame, t);
  last_t_ = t;
  return f_;
}

Eigen::Vector3d HandTracker::choose_anchor(const HandFrame& frame, bool palm_sane, double t) {
  const JointLocation& P = frame[HandJoint::Palm];
  const JointLocation& Wr = frame[HandJoint::Wrist];
  const Eigen::Vector3d from_wrist = Wr.position + palm_from_wrist_;
  Eigen::Vector3d anchor = palm_sane ? P.position : from_wrist;
  if (palm_sane && frame.active && sane(Wr)) {
    const Eigen::Vector3d offset = P.position - Wr.position;
    if (!palm_from_wrist_known_ || (P.position - from_wrist).norm() <= o_.max_rigid_mismatch) {
      // Consistent: follow the offset (slowly, 2 Hz: it is rigid; only the jitter changes it).
      palm_from_wrist_ =
          palm_from_wrist_known_
              ? Eigen::Vector3d(palm_from_wrist_ + OneEuroFilter::alpha(2.0, t - last_t_) * (offset - palm_from_wrist_))
              : offset;
      palm_from_wrist_known_ = true;
      mismatch_since_ = t;
    } else if (t - mismatch_since_ > o_.joint_hold) {
      palm_from_wrist_ = offset;  // a lasting change is no glitch: accept it
      mismatch_since_ = t;
    } else if (anchor_.initialised()) {
      const Eigen::Vector3d expected = anchor_.value() + f_.palm_velocity * (t - last_t_);
      if ((from_wrist - expected).norm() < (P.position - expected).norm()) anchor = from_wrist;
    }
  }
  return anchor;
}

void HandTracker::continue_track(const Eigen::Vector3d& anchor, double t) {
  // A new track after a long loss (or a long gap between frames), or a jump on reacquisition.
  if (ever_present_) {
    const double gap = t - last_present_t_;
    bool restart = gap > o_.tracking_grace;
    if (!restart && !was_present_) {
      // Farther than a hand can move while unseen: the runtime re-localised it.
      restart =
          anchor_.initialised() && (anchor - anchor_.value()).norm() > o_.reacquire_jump + o_.max_hand_speed * gap;
    }
    if (restart) {
      restart_filters();
      f_.discontinuity = true;
    }
  }
  ever_present_ = was_present_ = true;
  last_present_t_ = t;
  f_.present = true;
  f_.lost_for = 0.0;
}

void HandTracker::filter_joints(const HandFrame& frame, const Eigen::Vector3d& anchor, double t) {
  const JointLocation& P = frame[HandJoint::Palm];
  // The hand's motion and its shape are filtered apart: the palm (anchor) and its orientation
  // in the world, every joint in the palm's frame. A fast or turning hand then lags as one rigid
  // piece: joints whose filters restarted after a dropout do not lag less than their neighbours,
  // and a finger does not seem to bend while the hand turns, as it would if each joint lagged by
  // its own amount in world coordinates; a joint held through a dropout moves with the hand.
  // Joints are taken into the palm frame with the measured orientation and brought back with the
  // filtered one, so orientation jitter cancels to first order instead of shaking the fingers.
  const Eigen::Vector3d& anchor_hat = anchor_.filter(anchor, t);
  const double qn = P.orientation.norm();
  const bool orientation_ok = P.orientation_valid() && std::isfinite(qn) && qn > 0.5 && qn < 1.5;
  if (orientation_ok) rotation_.filter(P.orientation, t);
  const Eigen::Quaterniond to_local = (orientation_ok ? P.orientation.normalized() : rotation_.value()).conjugate();
  const Eigen::Quaterniond& to_world = rotation_.value();
  for (std::size_t j = 0; j < frame.joints.size(); ++j) {
    const JointLocation& J = frame.joints[j];
    OneEuroFilter& F = filters_[j];
    bool take = sane(J) && (J.position - anchor).norm() <= o_.max_joint_distance;
    const Eigen::Vector3d rel = to_local * (J.position - anchor);
    if (take && F.initialised()) {
      const double since = t - last_valid_[j];
      if (since > o_.joint_hold) {
        F.reset();  // stale: start again from this sample
      } else if ((rel - F.value()).norm() > o_.max_joint_jitter + o_.max_joint_speed * since) {
        take = false;  // a one-frame spike
      }
    }
    if (take) {
      F.filter(rel, t);
      last_valid_[j] = t;
      usable_[j] = true;
    } else {
      usable_[j] = usable_[j] && F.initialised() && t - last_valid_[j] <= o_.joint_hold;
    }
    if (F.initialised()) x_[j] = anchor_hat + to_world * F.value();
  }
}

void HandTracker::compute_features(const HandFrame& frame, double t) {
  const Joints J{x_, usable_};
  const bool right = side_ == Side::Right;

  // The palm frame from positions: forward (wrist to middle knuckle) and across (little knuckle
  // to index knuckle). For a right hand across x forward points out of the back of the hand.
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  const bool across_known = J.ok(HandJoint::IndexProximal) && J.ok(HandJoint::LittleProximal);
  if (across_known) across = (J.X(HandJoint::IndexProximal) - J.X(HandJoint::LittleProximal)).normalized();

  // The palm's orientation: the filtered palm orientation.
  f_.orientation_known = rotation_.initialised();
  f_.palm_orientation = rotation_.value();

  const std::optional<Eigen::Vector3d> normal = palm_normal(J, frame, across, across_known, right);
  update_fingers(across, across_known);
  update_hand_shape();
  update_pinch(t);
  update_direction();
  f_.index_tip_known = J.ok(HandJoint::IndexTip);
  if (f_.index_tip_known) f_.index_tip = J.X(HandJoint::IndexTip);
  update_palm(t, normal);
}

void HandTracker::update_fingers(const Eigen::Vector3d& across, bool across_known) {
  const Joints J{x_, usable_};
  const bool right = side_ == Side::Right;
  for (int fi = 0; fi < kFingerCount; ++fi) {
    const Finger finger = static_cast<Finger>(fi);
    FingerState& s = f_.fingers[static_cast<std::size_t>(fi)];
    const int n = finger_joint_count(finger);
    bool known = true;
    for (int k = 0; k < n; ++k) known = known && J.ok(finger_joint(finger, k));
    s.known = known;
    if (!known) continue;
    s.curl = std::clamp(finger_flexion(J, finger, across, across_known, right), 0.0, 1.0);
    if (finger == Finger::Thumb) {
      s.curled = o_.thumb_curled.above(s.curled, s.curl);
      s.extended = !s.curled;
    } else {
      s.extended = o_.finger_extended.below(s.extended, s.curl);
      s.curled = o_.finger_curled.above(s.curled, s.curl);
    }
  }
}

void HandTracker::update_hand_shape() {
  const auto& F = f_.fingers;
  f_.grab_known = F[1].known && F[2].known && F[3].known && F[4].known;
  if (f_.grab_known) {
    f_.grab = 0.25 * (F[1].curl + F[2].curl + F[3].curl + F[4].curl);
    f_.fist = o_.fist.above(f_.fist, f_.grab);
  }
  // Derived states follow their fingers' hysteretic states, so they switch with hysteresis too.
  f_.open = F[1].extended && F[2].extended && F[3].extended && F[4].extended && !F[0].curled;
  f_.pointing = F[1].extended && F[2].curled && F[3].curled && F[4].curled;
  const double ext = o_.finger_extended.enter, cur = o_.finger_curled.enter;
  f_.open_firm = f_.open && F[1].curl <= ext && F[2].curl <= ext && F[3].curl <= ext && F[4].curl <= ext &&
                 F[0].curl < o_.thumb_curled.leave;
  f_.pointing_firm = f_.pointing && F[1].curl <= ext && F[2].curl >= cur && F[3].curl >= cur && F[4].curl >= cur;
}

void HandTracker::update_pinch(double t) {
  const Joints J{x_, usable_};
  const auto& F = f_.fingers;
  // Pinch: only after the hand has been seen open (a hand that arrives pinched, holding a pen,
  // says nothing), and not in a fist.
  f_.pinch_known = J.ok(HandJoint::ThumbTip) && J.ok(HandJoint::IndexTip);
  if (f_.pinch_known) {
    f_.pinch_distance = (J.X(HandJoint::ThumbTip) - J.X(HandJoint::IndexTip)).norm();
    f_.pinch_point = 0.5 * (J.X(HandJoint::ThumbTip) + J.X(HandJoint::IndexTip));
    if (f_.pinching) {
      f_.pinching = o_.pinch.below(true, f_.pinch_distance);
    } else if (pinch_armed_) {
      if (o_.pinch.below(false, f_.pinch_distance) && (!F[1].known || F[1].curl <= o_.pinch_max_index_curl)) {
        f_.pinching = true;
        f_.pinch_since = t;
      }
    }
    if (!f_.pinching) pinch_armed_ = pinch_armed_ || f_.pinch_distance >= o_.pinch.leave;
    if (f_.pinching) pinch_armed_ = false;
  }
}

void HandTracker::update_direction() {
  const Joints J{x_, usable_};
  f_.direction_known = J.ok(HandJoint::Wrist) && J.ok(HandJoint::MiddleProximal);
  if (f_.direction_known) {
    const Eigen::Vector3d d = J.X(HandJoint::MiddleProximal) - J.X(HandJoint::Wrist);
    if (d.norm() > 1e-9) {
      f_.direction = d.normalized();
      f_.raised = o_.hand_raised.above(f_.raised, f_.direction.dot(o_.up.normalized()));
    }
  }
}

void HandTracker::update_palm(double t, const std::optional<Eigen::Vector3d>& normal) {
  // Palm position: the filtered anchor (the palm joint, or the wrist carried to it).
  const bool palm_known = anchor_.initialised();
  const Eigen::Vector3d palm = anchor_.value();
  // Palm, its velocity (difference of filtered positions, low-passed) and states.
  f_.palm_known = palm_known;
  if (palm_known) {
    if (velocity_started_ && t > velocity_t_) {
      const double dt = t - velocity_t_;
      const Eigen::Vector3d v = (palm - velocity_palm_) / dt;
      f_.palm_velocity += OneEuroFilter::alpha(o_.velocity_cutoff, dt) * (v - f_.palm_velocity);
    } else if (!velocity_started_) {
      f_.palm_velocity.setZero();
    }
    velocity_started_ = true;
    velocity_t_ = t;
    velocity_palm_ = palm;
    f_.palm_position = palm;
    f_.still = o_.still.below(f_.still, f_.palm_velocity.norm());
  }
  if (normal) {
    f_.palm_normal = *normal;
    f_.palm_down = o_.palm_down.above(f_.palm_down, normal->dot(-o_.up.normalized()));
  }
}

}  // namespace semcage::gestures
