#include "gesture_scenarios.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace semcage::gestures::test {
namespace {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kRate = 90.0;

double angle(const Vector3d& a, const Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// v turned by a random angle up to max_angle about a random axis perpendicular to it.
Vector3d tilt(Random& rng, const Vector3d& v, double max_angle) {
  Vector3d k = rng.unit_vector();
  k = (k - k.dot(v.normalized()) * v.normalized());
  if (k.norm() < 1e-6) return v;
  return AngleAxisd(rng.uniform(0.0, max_angle), k.normalized()) * v;
}

HandPose placed(HandPose shape, const Vector3d& position, const Quaterniond& q, double scale) {
  shape.palm_position = position;
  shape.palm_orientation = q;
  shape.scale = scale;
  return shape;
}

HandPose relaxed_shape(Random& rng) {
  HandPose p = relaxed_hand();
  for (double& c : p.curl) c = std::clamp(c + rng.uniform(-0.07, 0.07), 0.0, 1.0);
  for (double& s : p.spread) s = rng.uniform(-0.05, 0.08);
  return p;
}
HandPose open_shape(Random& rng) {
  HandPose p = open_hand();
  p.curl[0] = rng.uniform(0.0, 0.3);
  for (std::size_t k = 1; k < 5; ++k) p.curl[k] = rng.uniform(0.0, 0.12);
  for (double& s : p.spread) s = rng.uniform(0.0, 0.15);
  return p;
}
HandPose fist_shape(Random& rng) {
  HandPose p = fist();
  p.curl[0] = rng.uniform(0.6, 0.9);
  for (std::size_t k = 1; k < 5; ++k) p.curl[k] = rng.uniform(0.85, 1.0);
  return p;
}
HandPose pointing_shape(Random& rng) {
  HandPose p = pointing_hand();
  p.curl[0] = rng.uniform(0.3, 0.8);
  p.curl[1] = rng.uniform(0.0, 0.12);
  for (std::size_t k = 2; k < 5; ++k) p.curl[k] = rng.uniform(0.75, 1.0);
  return p;
}
HandPose pinch_shape(Random& rng) {
  HandPose p = pinching_hand();
  p.curl[1] = rng.uniform(0.3, 0.5);
  for (std::size_t k = 2; k < 5; ++k) p.curl[k] = rng.uniform(0.3, 0.7);
  p.pinch = rng.uniform(0.9, 1.0);
  return p;
}

double side_sign(Side s) { return s == Side::Left ? -1.0 : 1.0; }

// The hand not taking part in a one-hand trial: out of tracking, hanging at the side, or
// resting on the desk.
PoseTrack off_hand(Random& rng, Side side) {
  const double sx = side_sign(side);
  const double u = rng.uniform();
  if (u < 0.4) {
    HandPose p;
    p.tracked = false;
    return PoseTrack(p);
  }
  if (u < 0.7) {
    return PoseTrack(placed(relaxed_shape(rng), Vector3d(sx * 0.24, 0.85, -0.05),
                            palm_orientation(Vector3d(-sx, 0, 0), Vector3d(0, -1, 0)), rng.uniform(0.85, 1.15)));
  }
  return PoseTrack(placed(relaxed_shape(rng), Vector3d(sx * rng.uniform(0.15, 0.3), 1.13, rng.uniform(-0.45, -0.3)),
                          palm_orientation(tilt(rng, Vector3d(0, -1, 0), 10 * kDeg), Vector3d(-sx * 0.2, 0, -1)),
                          rng.uniform(0.85, 1.15)));
}

std::vector<TrackingFrame> render(const PoseTrack& left, const PoseTrack& right, const View& view,
                                  TrackingSimulator& sim) {
  const double duration = std::max(left.duration(), right.duration());
  return render_sequence(
      [&](double t, HandPose& l, HandPose& r, View& v) {
        l = left.at(t);
        r = right.at(t);
        v = view;
      },
      duration, kRate, &sim);
}

Trial drag_trial(Random& rng, TrackingSimulator& sim, const GestureOptions& o) {
  Trial trial;
  const Side side = o.drag_hand;
  const double sx = side_sign(side);
  const double scale = rng.uniform(0.85, 1.15);
  const Vector3d p0(sx * rng.uniform(-0.12, 0.2), rng.uniform(1.25, 1.45), rng.uniform(-0.5, -0.35));
  const Quaterniond q =
      palm_orientation(tilt(rng, Vector3d(0, -1, 0), 50 * kDeg), tilt(rng, Vector3d(0, 0, -1), 25 * kDeg));
  Vector3d D = rng.unit_vector() * rng.uniform(0.03, 0.3);
  D.y() *= 0.6;
  const HandPose point = pointing_shape(rng);
  // Opening the hand extends the other fingers; the index, already straight, stays as it is,
  // so its tip's displacement over the gesture is D.
  HandPose opened = open_shape(rng);
  opened.curl[1] = point.curl[1];
  opened.spread[1] = point.spread[1];
  PoseTrack h(placed(relaxed_shape(rng), p0, q, scale));
  h.hold(rng.uniform(0.3, 0.6))
      .move_to(placed(point, p0, q, scale), rng.uniform(0.2, 0.35))
      .hold(rng.uniform(0.4, 0.6))
      .move_to(placed(point, p0 + D, q, scale), rng.uniform(0.4, 1.2))
      .hold(rng.uniform(0.3, 0.5))
      .move_to(placed(opened, p0 + D, q, scale), rng.uniform(0.2, 0.35))
      .hold(0.4)
      .move_to(placed(relaxed_shape(rng), p0 + D, q, scale), 0.3)
      .hold(0.2);
  PoseTrack other = off_hand(rng, side == Side::Left ? Side::Right : Side::Left);
  trial.frames = side == Side::Left ? render(h, other, default_view(), sim) : render(other, h, default_view(), sim);
  trial.expect.kind = GestureKind::FingerDrag;
  trial.expect.hand = side;
  trial.expect.translation = o.drag_gain * D;
  return trial;
}

Trial rotation_trial(Random& rng, TrackingSimulator& sim) {
  Trial trial;
  const double scale = rng.uniform(0.85, 1.15);
  const Vector3d c(rng.uniform(-0.1, 0.1), rng.uniform(1.25, 1.45), rng.uniform(-0.5, -0.38));
  const double sep = rng.uniform(0.2, 0.45);
  const Vector3d axis0 = AngleAxisd(rng.uniform(-30, 30) * kDeg, Vector3d::UnitY()) *
                         (AngleAxisd(rng.uniform(-20, 20) * kDeg, Vector3d::UnitZ()) * Vector3d::UnitX());
  const Vector3d fingers(0, 0.3, -1);
  const Quaterniond ql = palm_orientation(axis0, fingers), qr = palm_orientation(-axis0, fingers);
  const Vector3d pl = c - 0.5 * sep * axis0, pr = c + 0.5 * sep * axis0;
  Vector3d k = rng.unit_vector();
  k = (k - k.dot(axis0) * axis0).normalized();
  const double theta = rng.uniform(15, 75) * kDeg;

  // Shapes on tracks; the rotation of both hands about c by phi(t).
  const double t_open = rng.uniform(0.3, 0.5), t_hold = rng.uniform(0.45, 0.6), t_rot = rng.uniform(0.6, 1.5),
               t_after = rng.uniform(0.3, 0.45);
  PoseTrack sl(relaxed_shape(rng)), sr(relaxed_shape(rng));
  const HandPose ol = open_shape(rng), orr = open_shape(rng), fl = fist_shape(rng), fr = fist_shape(rng);
  sl.hold(t_open).move_to(ol, 0.3).hold(t_hold + t_rot + t_after).move_to(fl, 0.3).hold(0.4);
  sr.hold(t_open).move_to(orr, 0.3).hold(t_hold + t_rot + t_after).move_to(fr, 0.3).hold(0.4);
  const double r0 = t_open + 0.3 + t_hold;
  const double duration = sl.duration();
  const View view = default_view();
  trial.frames = render_sequence(
      [&](double t, HandPose& l, HandPose& r, View& v) {
        const double phi = theta * minimum_jerk((t - r0) / t_rot);
        const AngleAxisd R(phi, k);
        l = placed(sl.at(t), c + R * (pl - c), Quaterniond(R) * ql, scale);
        r = placed(sr.at(t), c + R * (pr - c), Quaterniond(R) * qr, scale);
        v = view;
      },
      duration, kRate, &sim);
  trial.expect.kind = GestureKind::Rotation;
  trial.expect.two_handed = true;
  trial.expect.a_s = axis0;
  trial.expect.a_e = AngleAxisd(theta, k) * axis0;
  return trial;
}

Trial scaling_trial(Random& rng, TrackingSimulator& sim) {
  Trial trial;
  const Side side = rng.chance(0.5) ? Side::Left : Side::Right;
  const double sx = side_sign(side);
  const double scale = rng.uniform(0.85, 1.15);
  View view = default_view();
  view.orientation = Quaterniond(AngleAxisd(rng.uniform(-20, 20) * kDeg, Vector3d::UnitY()) *
                                 AngleAxisd(rng.uniform(-15, 5) * kDeg, Vector3d::UnitX()));
  const Vector3d fwd = view.forward();
  const Vector3d right = view.orientation * Vector3d::UnitX();
  const Vector3d dir = tilt(rng, fwd, 5 * kDeg);
  const Vector3d target = view.position + rng.uniform(0.35, 0.6) * dir;
  // Fingers up and forward; the palm facing away, towards the user, or sideways.
  Vector3d fwd_h = fwd - fwd.dot(Vector3d::UnitY()) * Vector3d::UnitY();
  fwd_h.normalize();
  const double el = rng.uniform(35, 75) * kDeg;
  const Vector3d fingers = std::cos(el) * fwd_h + std::sin(el) * Vector3d::UnitY();
  const double u = rng.uniform();
  const Vector3d normal = u < 0.4 ? fwd_h : u < 0.7 ? Vector3d(-fwd_h) : Vector3d(-sx * right);
  const Quaterniond q = palm_orientation(normal, fingers);
  const bool grow = rng.chance(0.5);
  const HandPose shape = grow ? open_shape(rng) : fist_shape(rng);

  const Vector3d rest(sx * 0.25, 1.0, -0.2);
  const Quaterniond q_rest = palm_orientation(Vector3d(-sx, 0, 0), Vector3d(0, 0.2, -1));
  const double t_in = rng.uniform(0.6, 0.9), t_hold = rng.uniform(0.8, 2.5), t_out = rng.uniform(0.4, 0.6);
  PoseTrack h(placed(relaxed_shape(rng), rest, q_rest, scale));
  h.hold(0.3).move_to(placed(shape, target, q, scale), t_in).hold(t_hold);
  const double t_arrive = 0.3 + t_in;
  const double t_hold_end = t_arrive + t_hold;
  const double v = rng.uniform();
  double t_leave = 0.0;
  if (v < 0.3) {
    // The tracker loses the hand in view.
    HandPose gone = h.last();
    gone.tracked = false;
    h.move_to(gone, 1.0 / kRate).hold(0.5);
    t_leave = t_hold_end + 1.0 / kRate;
  } else {
    // Out of the view, sideways or down: 15° beyond the edge of the field of view.
    const double d_out = (target - view.position).norm();
    const Vector3d local =
        v < 0.65 ? Vector3d(sx * std::sin(std::abs(sx > 0 ? view.angle_right : view.angle_left) + 15 * kDeg), 0,
                            -std::cos(std::abs(sx > 0 ? view.angle_right : view.angle_left) + 15 * kDeg))
                 : Vector3d(0, -std::sin(std::abs(view.angle_down) + 15 * kDeg),
                            -std::cos(std::abs(view.angle_down) + 15 * kDeg));
    const Vector3d out = view.position + d_out * (view.orientation * local);
    h.move_to(placed(shape, out, q, scale), t_out).hold(0.1);
    HandPose gone = h.last();
    gone.tracked = false;
    h.move_to(gone, 1.0 / kRate).hold(0.4);
    for (int i = 0;; ++i) {
      const double t = std::ceil(t_hold_end * kRate) / kRate + i / kRate;
      if (!view.contains(h.at(t).palm_position) || t > t_hold_end + t_out) {
        t_leave = t;
        break;
      }
    }
  }
  PoseTrack other = off_hand(rng, side == Side::Left ? Side::Right : Side::Left);
  trial.frames = side == Side::Left ? render(h, other, view, sim) : render(other, h, view, sim);
  trial.expect.kind = GestureKind::Scaling;
  trial.expect.hand = side;
  trial.expect.scale_direction = grow ? 1 : -1;
  trial.expect.t_arrive = t_arrive;
  trial.expect.t_leave = t_leave;
  return trial;
}

Trial swipe_trial(Random& rng, TrackingSimulator& sim, const GestureOptions& o) {
  Trial trial;
  const Side side = rng.chance(0.5) ? Side::Left : Side::Right;
  const double sx = side_sign(side);
  const double scale = rng.uniform(0.85, 1.15);
  const bool down = rng.chance(0.5);
  const Vector3d p0(sx * rng.uniform(-0.05, 0.18), down ? rng.uniform(1.35, 1.5) : rng.uniform(1.22, 1.32),
                    rng.uniform(-0.45, -0.35));
  const Quaterniond q =
      palm_orientation(tilt(rng, Vector3d(0, -1, 0), 15 * kDeg),
                       AngleAxisd(rng.uniform(-20, 20) * kDeg, Vector3d::UnitY()) * Vector3d(-sx * 0.2, 0, -1));
  const double travel = rng.uniform(0.15, 0.28);
  const double t_stroke = travel / rng.uniform(0.8, 1.3);
  const Vector3d p1 = p0 + (down ? -travel : travel) * Vector3d::UnitY();
  const HandPose open = open_shape(rng);
  PoseTrack h(placed(relaxed_shape(rng), p0, q, scale));
  h.hold(rng.uniform(0.3, 0.5))
      .move_to(placed(open, p0, q, scale), 0.3)
      .hold(rng.uniform(0.25, 0.4))
      .move_to(placed(open, p1, q, scale), t_stroke)
      .hold(rng.uniform(0.2, 0.4))
      .move_to(placed(open, p0, q, scale), rng.uniform(0.8, 1.5))  // the slow way back
      .move_to(placed(relaxed_shape(rng), p0, q, scale), 0.3)
      .hold(0.3);
  PoseTrack other = off_hand(rng, side == Side::Left ? Side::Right : Side::Left);
  trial.frames = side == Side::Left ? render(h, other, default_view(), sim) : render(other, h, default_view(), sim);
  trial.expect.kind = GestureKind::Swipe;
  trial.expect.hand = side;
  trial.expect.level = down == o.swipe_down_is_next ? CommandKind::NextLevel : CommandKind::PreviousLevel;
  return trial;
}

Trial select_trial(Random& rng, TrackingSimulator& sim) {
  Trial trial;
  const Side side = rng.chance(0.5) ? Side::Left : Side::Right;
  const double sx = side_sign(side);
  const double scale = rng.uniform(0.85, 1.15);
  const Vector3d p0(sx * rng.uniform(-0.05, 0.2), rng.uniform(1.2, 1.45), rng.uniform(-0.45, -0.3));
  const Quaterniond q = palm_orientation(tilt(rng, Vector3d(-sx, -1, 0).normalized(), 40 * kDeg),
                                         tilt(rng, Vector3d(0, 0.2, -1), 25 * kDeg));
  PoseTrack h(placed(relaxed_shape(rng), p0, q, scale));
  h.hold(rng.uniform(0.3, 0.5))
      .move_to(placed(pinch_shape(rng), p0, q, scale), rng.uniform(0.15, 0.35))
      .hold(rng.uniform(0.3, 0.8))
      .move_to(placed(relaxed_shape(rng), p0, q, scale), 0.25)
      .hold(0.4);
  PoseTrack other = off_hand(rng, side == Side::Left ? Side::Right : Side::Left);
  trial.frames = side == Side::Left ? render(h, other, default_view(), sim) : render(other, h, default_view(), sim);
  trial.expect.kind = GestureKind::Select;
  trial.expect.hand = side;
  return trial;
}

Trial stretch_trial(Random& rng, TrackingSimulator& sim) {
  Trial trial;
  const double scale = rng.uniform(0.85, 1.15);
  const Vector3d c(rng.uniform(-0.1, 0.1), rng.uniform(1.25, 1.45), rng.uniform(-0.5, -0.38));
  const Vector3d axis0 = AngleAxisd(rng.uniform(-30, 30) * kDeg, Vector3d::UnitY()) *
                         (AngleAxisd(rng.uniform(-30, 30) * kDeg, Vector3d::UnitZ()) * Vector3d::UnitX());
  const double sep0 = rng.uniform(0.26, 0.42);
  const double sep1 = std::clamp(sep0 * rng.uniform(0.5, 2.0), 0.2, 0.7);
  const Quaterniond ql = palm_orientation(tilt(rng, Vector3d(0.5, -1, 0), 20 * kDeg), Vector3d(0.2, 0.2, -1));
  const Quaterniond qr = palm_orientation(tilt(rng, Vector3d(-0.5, -1, 0), 20 * kDeg), Vector3d(-0.2, 0.2, -1));
  const HandPose pl = pinch_shape(rng), pr = pinch_shape(rng);
  const double lag = rng.uniform(-0.04, 0.04);
  const double t0 = rng.uniform(0.3, 0.5), t_hold = rng.uniform(0.4, 0.55), t_move = rng.uniform(0.5, 1.2),
               t_after = rng.uniform(0.3, 0.45);
  auto track = [&](const HandPose& pinch, const Quaterniond& q, double sign, double delay) {
    const Vector3d a = c + sign * 0.5 * sep0 * axis0, b = c + sign * 0.5 * sep1 * axis0;
    PoseTrack h(placed(relaxed_shape(rng), a, q, scale));
    h.hold(t0 + delay)
        .move_to(placed(pinch, a, q, scale), 0.2)
        .hold(t_hold - delay)
        .move_to(placed(pinch, b, q, scale), t_move)
        .hold(t_after + delay)
        .move_to(placed(relaxed_shape(rng), b, q, scale), 0.25)
        .hold(0.4 - delay);
    return h;
  };
  const PoseTrack left = track(pl, ql, -1.0, std::max(lag, 0.0));
  const PoseTrack right = track(pr, qr, 1.0, std::max(-lag, 0.0));
  trial.frames = render(left, right, default_view(), sim);
  // The clean pinch points before and after the move.
  auto pinch_axis = [&](double t) {
    const HandFrame l = synthesize_hand(left.at(t), Side::Left), r = synthesize_hand(right.at(t), Side::Right);
    const Vector3d a = 0.5 * (l[HandJoint::ThumbTip].position + l[HandJoint::IndexTip].position);
    const Vector3d b = 0.5 * (r[HandJoint::ThumbTip].position + r[HandJoint::IndexTip].position);
    return Vector3d(b - a);
  };
  const Vector3d d0 = pinch_axis(t0 + 0.2 + t_hold - 0.05), d1 = pinch_axis(t0 + 0.2 + t_hold + t_move + 0.1);
  trial.expect.kind = GestureKind::Stretch;
  trial.expect.two_handed = true;
  trial.expect.stretch = d1.norm() / d0.norm();
  trial.expect.stretch_d0 = d0.norm();
  trial.expect.axis = d0.normalized();
  return trial;
}

// Both fists hold the scene, then carry it: their midpoint moves, they turn about the vertical
// and their distance changes, each hand turning with the pair.
Trial grab_trial(Random& rng, TrackingSimulator& sim) {
  Trial trial;
  const double scale = rng.uniform(0.85, 1.15);
  const Vector3d c0(rng.uniform(-0.1, 0.1), rng.uniform(1.2, 1.4), rng.uniform(-0.5, -0.38));
  const Vector3d c1 = c0 + Vector3d(rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
  const double yaw = rng.uniform(-40, 40) * kDeg;
  const Vector3d axis0 = AngleAxisd(rng.uniform(-20, 20) * kDeg, Vector3d::UnitY()) * Vector3d::UnitX();
  const Vector3d axis1 = AngleAxisd(yaw, Vector3d::UnitY()) * axis0;
  const double sep0 = rng.uniform(0.25, 0.4), sep1 = std::clamp(sep0 * rng.uniform(0.6, 1.6), 0.16, 0.65);
  const Quaterniond ql = palm_orientation(tilt(rng, Vector3d(0.5, -1, 0), 15 * kDeg), Vector3d(0.2, 0.2, -1));
  const Quaterniond qr = palm_orientation(tilt(rng, Vector3d(-0.5, -1, 0), 15 * kDeg), Vector3d(-0.2, 0.2, -1));
  const Quaterniond turn(AngleAxisd(yaw, Vector3d::UnitY()));
  const HandPose fl = fist_shape(rng), fr = fist_shape(rng);
  const double lag = rng.uniform(-0.04, 0.04);
  const double t0 = rng.uniform(0.3, 0.5), t_hold = rng.uniform(0.7, 0.85), t_move = rng.uniform(0.6, 1.3),
               t_after = rng.uniform(0.3, 0.45);
  auto track = [&](const HandPose& fist, const Quaterniond& q, double sign, double delay) {
    const Vector3d a = c0 + sign * 0.5 * sep0 * axis0, b = c1 + sign * 0.5 * sep1 * axis1;
    PoseTrack h(placed(relaxed_shape(rng), a, q, scale));
    h.hold(t0 + delay)
        .move_to(placed(fist, a, q, scale), 0.25)
        .hold(t_hold - delay)
        .move_to(placed(fist, b, turn * q, scale), t_move)
        .hold(t_after + delay)
        .move_to(placed(relaxed_shape(rng), b, turn * q, scale), 0.25)
        .hold(0.4 - delay);
    return h;
  };
  const PoseTrack left = track(fl, ql, -1.0, std::max(lag, 0.0));
  const PoseTrack right = track(fr, qr, 1.0, std::max(-lag, 0.0));
  trial.frames = render(left, right, default_view(), sim);
  // The clean palms before and after the move.
  auto palms = [&](double t) {
    const HandFrame l = synthesize_hand(left.at(t), Side::Left), r = synthesize_hand(right.at(t), Side::Right);
    return std::pair<Vector3d, Vector3d>(l[HandJoint::Palm].position, r[HandJoint::Palm].position);
  };
  const auto [l0, r0] = palms(t0 + 0.25 + t_hold - 0.05);
  const auto [l1, r1] = palms(t0 + 0.25 + t_hold + t_move + 0.1);
  trial.expect.kind = GestureKind::SceneGrab;
  trial.expect.two_handed = true;
  trial.expect.translation = 0.5 * (l1 + r1) - 0.5 * (l0 + r0);
  trial.expect.stretch = (r1 - l1).norm() / (r0 - l0).norm();
  trial.expect.stretch_d0 = (r0 - l0).norm();
  const Vector3d h0(r0.x() - l0.x(), 0, r0.z() - l0.z()), h1(r1.x() - l1.x(), 0, r1.z() - l1.z());
  trial.expect.yaw = std::atan2(Vector3d::UnitY().dot(h0.cross(h1)), h0.dot(h1));
  return trial;
}

}  // namespace

TrackingNoise random_noise(Random& rng) {
  TrackingNoise n;
  n.position_sigma = rng.uniform(0.0005, 0.003);
  n.hand_sigma = rng.uniform(0.0, 0.0015);
  n.orientation_sigma = rng.uniform(0.005, 0.03);
  n.joint_dropout = rng.uniform(0.0, 0.02);
  n.untracked = 0.05;
  n.hand_dropout = rng.uniform(0.0, 0.01);
  n.max_dropout_frames = 4;
  // SEMCAGE_CLEAN=1: the same trials without tracker noise (for looking into a failure).
  if (std::getenv("SEMCAGE_CLEAN") != nullptr) return TrackingNoise{};
  return n;
}

Trial make_trial(GestureKind kind, std::uint64_t seed, const GestureOptions& options) {
  Random rng(seed * 7919 + static_cast<std::uint64_t>(kind));
  TrackingSimulator sim(random_noise(rng), seed);
  Trial t;
  switch (kind) {
    case GestureKind::FingerDrag:
      t = drag_trial(rng, sim, options);
      break;
    case GestureKind::Rotation:
      t = rotation_trial(rng, sim);
      break;
    case GestureKind::Scaling:
      t = scaling_trial(rng, sim);
      break;
    case GestureKind::Swipe:
      t = swipe_trial(rng, sim, options);
      break;
    case GestureKind::Select:
      t = select_trial(rng, sim);
      break;
    case GestureKind::Stretch:
      t = stretch_trial(rng, sim);
      break;
    case GestureKind::SceneGrab:
      t = grab_trial(rng, sim);
      break;
  }
  t.name = std::string(gesture_name(kind)) + " #" + std::to_string(seed);
  return t;
}

// ---- Non-gesture motion -----------------------------------------------------------------------

// Builds a hand's motion (position, orientation) and shape (curls, pinch, tracked) on two tracks,
// so the shape can change during a move, as a reaching hand opens and closes on the way.
struct NonGestureSession::Script {
  Random& rng;
  Side side;
  double sx;
  double scale;
  PoseTrack motion, shape;

  Script(Random& r, Side s) : rng(r), side(s), sx(side_sign(s)), scale(r.uniform(0.85, 1.15)) {
    HandPose p = relaxed_shape(rng);
    p.palm_position = Vector3d(sx * 0.24, 0.85, -0.05);
    p.palm_orientation = palm_orientation(Vector3d(-sx, 0, 0), Vector3d(0, -1, 0));
    p.scale = scale;
    p.tracked = false;
    motion = PoseTrack(p);
    shape = PoseTrack(p);
  }
  double end() const { return motion.duration(); }
  HandPose at_place(const Vector3d& pos, const Quaterniond& q) const {
    HandPose p = motion.last();
    p.palm_position = pos;
    p.palm_orientation = q;
    return p;
  }
  HandPose with(const HandPose& s, bool tracked = true) const {
    HandPose p = s;
    p.scale = scale;
    p.tracked = tracked;
    return p;
  }
  // A move whose duration grows with its length, at an everyday pace (0.3-0.6 m/s on average).
  double pace(const Vector3d& to) const {
    return 0.35 + (to - motion.last().palm_position).norm() / rng.uniform(0.3, 0.6);
  }
  void sync(double t) {
    motion.hold(std::max(0.0, t - motion.duration()));
    shape.hold(std::max(0.0, t - shape.duration()));
  }
  Vector3d desk_spot() const {
    return Vector3d(sx * rng.uniform(0.1, 0.3), 1.13 + rng.uniform(-0.01, 0.01), rng.uniform(-0.45, -0.28));
  }
  Quaterniond desk_orientation() const {
    return palm_orientation(tilt(rng, Vector3d(0, -1, 0), 12 * kDeg), Vector3d(-sx * 0.25, 0, -1));
  }

  void desk(double until) {
    const Vector3d p = desk_spot();
    const Quaterniond q = desk_orientation();
    HandPose s = relaxed_shape(rng);
    if (rng.chance(0.35))
      for (std::size_t k = 1; k < 5; ++k) s.curl[k] = rng.uniform(0.05, 0.25);  // flat
    const double t_move = pace(p);
    motion.move_to(at_place(p, q), t_move);
    shape.move_to(with(s), t_move);
    // Typing or tapping: fingers flex and relax; small slides on the desk.
    while (shape.duration() < until - 0.6) {
      HandPose tap = s;
      const std::size_t f = 1 + static_cast<std::size_t>(rng.uniform() * 4) % 4;
      tap.curl[f] = std::min(1.0, tap.curl[f] + rng.uniform(0.15, 0.35));
      shape.move_to(with(tap), rng.uniform(0.08, 0.2))
          .move_to(with(s), rng.uniform(0.08, 0.2))
          .hold(rng.uniform(0.05, 0.8));
      if (rng.chance(0.2)) {
        const Vector3d slide =
            motion.last().palm_position + Vector3d(rng.uniform(-0.04, 0.04), 0, rng.uniform(-0.04, 0.04));
        motion.hold(std::max(0.0, shape.duration() - motion.duration() - 0.4)).move_to(at_place(slide, q), 0.4);
      }
    }
    sync(until);
  }

  void side_idle(double until) {
    const Vector3d p(sx * 0.24, 0.85, -0.05);
    const Quaterniond q = palm_orientation(Vector3d(-sx, 0, 0), Vector3d(0, -1, 0));
    const double t_move = pace(p);
    motion.move_to(at_place(p, q), t_move);
    shape.move_to(with(relaxed_shape(rng)), t_move);
    // Out of the cameras' view the runtime usually loses the hand.
    if (rng.chance(0.7)) shape.move_to(with(shape.last(), false), 1.0 / kRate);
    sync(until);
    if (!shape.last().tracked) shape.move_to(with(shape.last(), true), 1.0 / kRate);
  }

  void front_idle(double until) {
    Vector3d p(sx * rng.uniform(0.06, 0.22), rng.uniform(1.0, 1.25), rng.uniform(-0.32, -0.15));
    const Vector3d n = tilt(rng, Vector3d(-sx * 0.5, rng.uniform(-1, 1), 0).normalized(), 40 * kDeg);
    const Quaterniond q = palm_orientation(n, Vector3d(-sx * 0.3, 0.1, -1));
    const double t_move = pace(p);
    motion.move_to(at_place(p, q), t_move);
    shape.move_to(with(relaxed_shape(rng)), t_move);
    while (motion.duration() < until - 0.5) {
      p += Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03));
      motion.move_to(at_place(p, q), rng.uniform(0.8, 2.0));
    }
    sync(until);
  }

  void wave(double until) {
    const Vector3d c(sx * rng.uniform(0.08, 0.25), rng.uniform(1.45, 1.7), rng.uniform(-0.42, -0.3));
    const Quaterniond q = palm_orientation(Vector3d(0, 0, -1), Vector3d(sx * 0.1, 1, 0));
    const double amp = rng.uniform(0.06, 0.15), hz = rng.uniform(1.5, 3.0);
    motion.move_to(at_place(c, q), pace(c));
    shape.move_to(with(open_shape(rng)), motion.duration() - shape.duration());
    int k = 0;
    while (motion.duration() < until - 0.7) {
      const double s = (k++ % 2 == 0) ? 1.0 : -1.0;
      const Quaterniond roll(AngleAxisd(s * 15 * kDeg, Vector3d(0, 0, -1)));
      motion.move_to(at_place(c + Vector3d(s * amp, 0, 0), roll * q), 0.5 / hz);
    }
    sync(motion.duration());
    // Then down to the desk or the side.
    if (rng.chance(0.5))
      desk(until);
    else
      side_idle(until);
  }

  void reach(double until) {
    const Vector3d target(sx * rng.uniform(-0.1, 0.35), rng.uniform(1.0, 1.55), rng.uniform(-0.6, -0.3));
    const Vector3d n = tilt(rng, Vector3d(-sx, -0.3, 0).normalized(), 35 * kDeg);
    const Quaterniond q = palm_orientation(n, (target - Vector3d(sx * 0.2, 1.3, 0.1)).normalized());
    // Reaches peak at 0.6-1.5 m/s.
    const double t_move = 0.4 + (target - motion.last().palm_position).norm() / rng.uniform(0.6, 1.2);
    const double start = motion.duration();
    motion.move_to(at_place(target, q), t_move);
    // Grip aperture opens to its widest at about 60 % of the transport, then closes on the object.
    HandPose aperture = relaxed_shape(rng);
    for (std::size_t f = 0; f < 5; ++f) aperture.curl[f] = rng.uniform(0.05, 0.2);
    HandPose grasp = relaxed_shape(rng);
    for (std::size_t f = 0; f < 5; ++f) grasp.curl[f] = rng.uniform(0.45, 0.7);
    shape.hold(std::max(0.0, start - shape.duration()))
        .move_to(with(aperture), 0.6 * t_move)
        .move_to(with(grasp), 0.4 * t_move + rng.uniform(0.0, 0.15));
    sync(std::min(until, std::max(motion.duration(), shape.duration()) + rng.uniform(0.3, 1.0)));
    // Carry it somewhere and let go, or bring it back.
    const Vector3d put =
        rng.chance(0.5) ? desk_spot() : Vector3d(sx * rng.uniform(0.05, 0.25), rng.uniform(1.05, 1.3), -0.25);
    motion.move_to(at_place(put, desk_orientation()), pace(put));
    sync(motion.duration());
    shape.move_to(with(relaxed_shape(rng)), rng.uniform(0.2, 0.4));
    sync(std::max(until, motion.duration()));
  }

  void gesticulate(double until) {
    while (motion.duration() < until - 0.3) {
      const Vector3d p(sx * rng.uniform(0.0, 0.3), rng.uniform(1.05, 1.45), rng.uniform(-0.45, -0.2));
      const Vector3d n = tilt(rng, Vector3d(-sx, rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)).normalized(), 45 * kDeg);
      const Quaterniond q = palm_orientation(n, Vector3d(rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.6), -1));
      HandPose s = relaxed_shape(rng);
      for (std::size_t f = 0; f < 5; ++f) s.curl[f] = rng.uniform(0.15, 0.55);
      // Talking hands peak at about 1 m/s.
      const double t = 0.25 + (p - motion.last().palm_position).norm() / rng.uniform(0.35, 0.6);
      motion.move_to(at_place(p, q), t);
      shape.move_to(with(s), t);
    }
    sync(until);
  }

  void clap(double until, double hz, double cycles, const Vector3d& centre) {
    const Quaterniond q = palm_orientation(Vector3d(-sx, 0, 0), Vector3d(0, 0.4, -1));
    motion.move_to(at_place(centre + Vector3d(sx * 0.12, 0, 0), q), 0.5);
    shape.move_to(with(open_shape(rng)), 0.5);
    for (int k = 0; k < static_cast<int>(cycles); ++k) {
      motion.move_to(at_place(centre + Vector3d(sx * 0.015, 0, 0), q), 0.5 / hz);
      motion.move_to(at_place(centre + Vector3d(sx * 0.12, 0, 0), q), 0.5 / hz);
    }
    sync(motion.duration());
    desk(std::max(until, motion.duration() + 1.5));
  }
};

NonGestureSession::NonGestureSession(double minutes, std::uint64_t seed, Activity only)
    : rate_(kRate), sim_(TrackingNoise{}, seed) {
  Random rng(seed);
  TrackingNoise noise;
  noise.position_sigma = 0.002;
  noise.hand_sigma = 0.001;
  noise.orientation_sigma = 0.02;
  noise.joint_dropout = 0.01;
  noise.untracked = 0.05;
  noise.hand_dropout = 0.005;
  sim_ = TrackingSimulator(noise, seed + 1);
  const double total = minutes * 60.0;
  n_ = static_cast<std::size_t>(total * rate_);

  Script L(rng, Side::Left), R(rng, Side::Right);
  auto note = [&](const std::string& what, double seconds) {
    for (auto& a : activities_)
      if (a.first == what) {
        a.second += seconds;
        return;
      }
    activities_.emplace_back(what, seconds);
  };
  // Activity draws: u picks among the single-hand activities below.
  auto pick = [&](Activity a, bool resting_partner) {
    switch (a) {
      case Activity::Desk:
        return rng.uniform(0.0, 0.30);
      case Activity::Idle:
        return rng.uniform(0.30, 0.60);
      case Activity::Waving:
        return resting_partner ? 0.05 : rng.uniform(0.60, 0.70);
      case Activity::Reaching:
        return resting_partner ? 0.05 : rng.uniform(0.70, 0.90);
      case Activity::Talking:
        return rng.uniform(0.90, 1.0);
      default:
        return rng.uniform();
    }
  };
  auto one = [&](Script& s, double until, double u) {
    const double start = s.end();
    std::string what;
    if (u < 0.30)
      s.desk(until), what = "resting on a desk, typing";
    else if (u < 0.45)
      s.side_idle(until), what = "idle at the side";
    else if (u < 0.60)
      s.front_idle(until), what = "idle in front";
    else if (u < 0.70)
      s.wave(until), what = "waving";
    else if (u < 0.90)
      s.reach(until), what = "reaching and grasping";
    else
      s.gesticulate(until), what = "talking with the hands";
    note(what, s.end() - start);
  };
  double t = 0.0;
  while (t < total + 1.0) {
    const double episode = rng.uniform(3.0, 9.0);
    const double until = t + episode;
    const double u = only == Activity::Any ? rng.uniform() : only == Activity::Clapping ? 0.0 : 1.0;
    if (u < 0.08) {
      const Vector3d centre(rng.uniform(-0.05, 0.05), rng.uniform(1.2, 1.35), rng.uniform(-0.35, -0.25));
      const double hz = rng.uniform(2.0, 3.0), cycles = std::floor(rng.uniform(3, 8));
      L.clap(until, hz, cycles, centre);
      R.clap(until, hz, cycles, centre);
      note("clapping", std::max(L.end(), R.end()) - t);
    } else if (u < 0.18) {
      L.gesticulate(until);
      R.gesticulate(until);
      note("talking with both hands", episode);
    } else if (only == Activity::Waving || only == Activity::Reaching) {
      // One hand waves or reaches, the other rests on the desk or idles.
      const bool left_active = rng.chance(0.5);
      one(L, until, left_active ? pick(only, false) : pick(Activity::Desk, true));
      one(R, until, left_active ? pick(Activity::Desk, true) : pick(only, false));
    } else {
      one(L, until, pick(only, false));
      one(R, until, pick(only, false));
    }
    t = std::max(L.end(), R.end());
    L.sync(t);
    R.sync(t);
  }
  motion_ = {L.motion, R.motion};
  shape_ = {L.shape, R.shape};

  // Looking around: the desk, the hands, the room. A generator of its own, so the head moves
  // the same whatever the session's length.
  Random head_rng(seed * 31 + 7);
  View v0 = default_view();
  HandPose head;
  head.palm_position = v0.position;
  head_ = PoseTrack(head);
  while (head_.duration() < total + 1.0) {
    HandPose h = head;
    const double yaw = head_rng.uniform(-30, 30) * kDeg;
    const double pitch = head_rng.chance(0.25) ? head_rng.uniform(-40, -25) * kDeg : head_rng.uniform(-15, 10) * kDeg;
    h.palm_orientation = Quaterniond(AngleAxisd(yaw, Vector3d::UnitY()) * AngleAxisd(pitch, Vector3d::UnitX()));
    h.palm_position = v0.position + Vector3d(head_rng.uniform(-0.03, 0.03), head_rng.uniform(-0.02, 0.02),
                                             head_rng.uniform(-0.03, 0.03));
    head_.move_to(h, head_rng.uniform(0.4, 1.2)).hold(head_rng.uniform(1.0, 4.0));
  }
}

const TrackingFrame& NonGestureSession::frame(std::size_t i) {
  const double t = static_cast<double>(i) / rate_;
  auto pose = [&](std::size_t h) {
    HandPose p = shape_[h].at(t);
    const HandPose m = motion_[h].at(t);
    p.palm_position = m.palm_position;
    p.palm_orientation = m.palm_orientation;
    return p;
  };
  frame_.t = t;
  frame_.view = default_view();
  const HandPose head = head_.at(t);
  frame_.view.position = head.palm_position;
  frame_.view.orientation = head.palm_orientation;
  frame_.left = synthesize_hand(pose(0), Side::Left);
  frame_.right = synthesize_hand(pose(1), Side::Right);
  sim_.apply(frame_.left, Side::Left);
  sim_.apply(frame_.right, Side::Right);
  return frame_;
}

// ---- Running and scoring ----------------------------------------------------------------------------

std::vector<GestureEvent> run(GestureRecognizer& r, const std::vector<TrackingFrame>& frames) {
  std::vector<GestureEvent> events;
  for (const TrackingFrame& f : frames)
    for (const GestureEvent& e : r.update(f)) events.push_back(e);
  for (const GestureEvent& e : r.stop()) events.push_back(e);
  return events;
}

std::string protocol_error(const std::vector<GestureEvent>& events) {
  bool open = false;
  bool have_update = false;
  Command last;
  SceneMotion last_scene;
  GestureKind kind = GestureKind::FingerDrag;
  const auto same = [](const SceneMotion& a, const SceneMotion& b) {
    return a.pivot == b.pivot && a.translation == b.translation && a.rotation.coeffs() == b.rotation.coeffs() &&
           a.scale == b.scale;
  };
  for (const GestureEvent& e : events) {
    if (e.gesture == GestureKind::SceneGrab) {  // no commands: the motion of the scene instead
      if (e.has_command) return "a scene grab with a command: " + describe(e);
      switch (e.phase) {
        case GesturePhase::Begin:
          if (open) return "begin inside a gesture: " + describe(e);
          open = true;
          kind = e.gesture;
          last_scene = SceneMotion{};
          break;
        case GesturePhase::Update:
          if (!open || e.gesture != kind) return "update outside its gesture: " + describe(e);
          last_scene = e.scene;
          break;
        case GesturePhase::End:
          if (!open || e.gesture != kind) return "end outside its gesture: " + describe(e);
          if (!same(e.scene, last_scene)) return "end does not repeat the last update: " + describe(e);
          if (e.reason == EndReason::None) return "end without a reason: " + describe(e);
          open = false;
          break;
        case GesturePhase::Trigger:
          return "a scene grab cannot trigger: " + describe(e);
      }
      continue;
    }
    if (e.has_command) {
      try {
        if (!(parse_command(to_string(e.command)) == e.command)) return "command does not round-trip: " + describe(e);
      } catch (const std::exception& ex) {
        return "command does not parse: " + describe(e) + ": " + ex.what();
      }
    }
    switch (e.phase) {
      case GesturePhase::Begin:
        if (open) return "begin inside a gesture: " + describe(e);
        if (e.has_command) return "begin with a command: " + describe(e);
        open = true;
        have_update = false;
        kind = e.gesture;
        break;
      case GesturePhase::Update:
        if (!open || e.gesture != kind) return "update outside its gesture: " + describe(e);
        if (!e.has_command) return "update without a command: " + describe(e);
        have_update = true;
        last = e.command;
        break;
      case GesturePhase::End:
        if (!open || e.gesture != kind) return "end outside its gesture: " + describe(e);
        if (e.has_command != have_update || (have_update && !(e.command == last)))
          return "end does not repeat the last update: " + describe(e);
        if (e.reason == EndReason::None) return "end without a reason: " + describe(e);
        open = false;
        break;
      case GesturePhase::Trigger:
        if (open) return "trigger inside a gesture: " + describe(e);
        if (!e.has_command) return "trigger without a command: " + describe(e);
        break;
    }
  }
  if (open) return "a gesture never ended";
  return "";
}

TrialScore score(const Trial& trial, const std::vector<GestureEvent>& events, const GestureOptions& o) {
  TrialScore s;
  const Expectation& x = trial.expect;
  const GestureEvent* engaged = nullptr;
  const GestureEvent* ended = nullptr;
  for (const GestureEvent& e : events) {
    if (!e.acknowledge()) continue;
    ++s.engagements;
    if (engaged == nullptr && e.gesture == x.kind && (x.two_handed ? e.two_handed : e.hand == x.hand)) engaged = &e;
  }
  if (engaged == nullptr) {
    s.why = "not recognised";
    for (const GestureEvent& e : events)
      if (e.acknowledge()) s.why += "; got " + describe(e);
    return s;
  }
  s.recognised = true;
  if (engaged->phase == GesturePhase::Begin) {
    for (const GestureEvent* e = engaged; e != events.data() + events.size(); ++e)
      if (e->phase == GesturePhase::End) {
        ended = e;
        break;
      }
    if (ended == nullptr || (!ended->has_command && x.kind != GestureKind::SceneGrab)) {
      s.why = "no edit";
      return s;
    }
  }
  bool ok = false;
  const Command& c = ended != nullptr ? ended->command : engaged->command;
  switch (x.kind) {
    case GestureKind::FingerDrag:
      s.error = (c.a - x.translation).norm();
      ok = s.error <= 0.005;
      break;
    case GestureKind::Rotation: {
      s.error = std::abs(angle(c.a, c.b) - angle(x.a_s, x.a_e));
      s.axis_error = angle(c.b, x.a_e);
      ok = s.error <= 3 * kDeg && s.axis_error <= 4 * kDeg;
      break;
    }
    case GestureKind::Scaling: {
      const double expected = x.scale_direction * std::log(o.scale_rate) * (x.t_leave - engaged->t);
      s.error = std::abs(std::log(c.value) - expected) / std::log(o.scale_rate);  // in seconds of scaling
      const double latency = engaged->t - x.t_arrive;
      ok = s.error <= 0.1 && latency >= o.scale_dwell - 0.25 && latency <= o.scale_dwell + 0.35;
      if (!ok && s.error <= 0.1) s.why = "engaged " + std::to_string(latency) + " s after the hand arrived";
      break;
    }
    case GestureKind::Swipe:
      ok = c.kind == x.level;
      break;
    case GestureKind::Select:
      ok = c.kind == CommandKind::Select && c.target == Target::Hovered;
      break;
    case GestureKind::Stretch:
      // The distance between the pinches at the end, as the stretch makes it, against the true
      // one: within 5 mm, as a drag's translation.
      s.error = std::abs(c.value - x.stretch) * x.stretch_d0;
      s.axis_error = angle(c.a, x.axis);
      ok = s.error <= 0.005 && s.axis_error <= 3 * kDeg;
      break;
    case GestureKind::SceneGrab: {
      // The midpoint carried within 5 mm, the distance between the hands (as the scale makes
      // it) within 5 mm, the turn within 3 degrees.
      const SceneMotion& m = ended->scene;
      const Eigen::AngleAxisd turn(m.rotation);
      const double yaw = turn.angle() * (turn.axis().y() < 0 ? -1.0 : 1.0);
      s.error = std::max((m.translation - x.translation).norm(), std::abs(m.scale - x.stretch) * x.stretch_d0);
      s.axis_error = std::abs(yaw - x.yaw);
      ok = s.error <= 0.005 && s.axis_error <= 3 * kDeg;
      if (!ok) {
        char b[256];
        std::snprintf(b, sizeof b, "expected moved %.4f %.4f %.4f, turned %.2f deg, scaled %.4f", x.translation.x(),
                      x.translation.y(), x.translation.z(), x.yaw / kDeg, x.stretch);
        s.why = "wrong parameters: " + describe(*ended) + "; " + b;
      }
      break;
    }
  }
  if (!ok && s.why.empty()) {
    char b[256];
    switch (x.kind) {
      case GestureKind::FingerDrag:
        std::snprintf(b, sizeof b, "expected translate %.4f %.4f %.4f", x.translation.x(), x.translation.y(),
                      x.translation.z());
        break;
      case GestureKind::Rotation:
        std::snprintf(b, sizeof b, "expected %.2f° to (%.3f %.3f %.3f)", angle(x.a_s, x.a_e) / kDeg, x.a_e.x(),
                      x.a_e.y(), x.a_e.z());
        break;
      case GestureKind::Scaling:
        std::snprintf(b, sizeof b, "expected %+d for %.3f s", x.scale_direction, x.t_leave - engaged->t);
        break;
      case GestureKind::Stretch:
        std::snprintf(b, sizeof b, "expected stretch %.4f %.3f %.3f %.3f", x.stretch, x.axis.x(), x.axis.y(),
                      x.axis.z());
        break;
      default:
        b[0] = 0;
    }
    s.why = "wrong parameters: " + to_string(c) + "; " + b;
  }
  if (ok && s.engagements > 1) {
    s.why = "extra engagements:";
    for (const GestureEvent& e : events)
      if (e.acknowledge()) s.why += " [" + describe(e) + "]";
  }
  s.correct = ok && s.engagements == 1;
  return s;
}

}  // namespace semcage::gestures::test
