// Synthetic hands: a kinematic skeleton (bone lengths after adult hand anthropometry, rounded),
// minimum-jerk motion between key poses (T. Flash, N. Hogan, "The coordination of arm
// movements", J. Neuroscience 5(7), 1985), and tracker noise. See synthetic_hand.h.

#include "semcage/gestures/synthetic_hand.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semcage::gestures {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

// The right hand in its local frame (metres): origin at the wrist, -Z towards the fingers, +Y
// out of the back of the hand, +X towards the little finger. The left hand mirrors x.
struct FingerGeometry {
  Vector3d base;                    // metacarpal joint (near the wrist)
  Vector3d knuckle;                 // proximal joint (MCP)
  std::array<double, 3> phalanges;  // proximal, intermediate, distal lengths
  double rest_spread;               // radians, towards +X
  double spread_sign;               // "away from the middle finger" in +X terms
};

const std::array<FingerGeometry, 4> kFingers = {{
    {{-0.012, 0.000, -0.010}, {-0.023, 0.000, -0.090}, {0.040, 0.023, 0.020}, -0.06, -1.0},  // index
    {{-0.002, 0.000, -0.010}, {-0.002, 0.000, -0.092}, {0.044, 0.027, 0.021}, 0.00, 1.0},    // middle
    {{0.009, 0.000, -0.010}, {0.017, -0.002, -0.086}, {0.041, 0.026, 0.021}, 0.06, 1.0},     // ring
    {{0.018, -0.002, -0.010}, {0.033, -0.005, -0.076}, {0.032, 0.019, 0.019}, 0.14, 1.0},    // little
}};
// The thumb: metacarpal base, and the lengths of metacarpal, proximal and distal bones.
const Vector3d kThumbBase{-0.020, -0.012, -0.020};
const std::array<double, 3> kThumbBones{0.046, 0.032, 0.026};
// Full flexion, radians: MCP, PIP, DIP of a finger; MCP, IP of the thumb.
constexpr std::array<double, 3> kFingerFlex{85 * kDeg, 100 * kDeg, 65 * kDeg};
constexpr std::array<double, 2> kThumbFlex{50 * kDeg, 70 * kDeg};
// The palm joint: the middle of the middle metacarpal.
const Vector3d kPalm = 0.5 * (kFingers[1].base + kFingers[1].knuckle);

// A bone frame from its direction towards the tip f and its back (nail) direction u, in the XR
// convention: +Z = -f, +Y = u, +X = Y x Z.
Quaterniond bone_frame(const Vector3d& f, const Vector3d& u) {
  Matrix3d M;
  const Vector3d z = -f.normalized();
  const Vector3d y = (u - u.dot(z) * z).normalized();
  M.col(0) = y.cross(z);
  M.col(1) = y;
  M.col(2) = z;
  return Quaterniond(M).normalized();
}

// Mirror of a right-hand local frame into the left hand's (x -> -x): conjugation by diag(-1,1,1).
Quaterniond mirror(const Quaterniond& q) { return Quaterniond(q.w(), q.x(), -q.y(), -q.z()); }

}  // namespace

HandPose open_hand() {
  HandPose p;
  p.curl = {0.05, 0.04, 0.04, 0.05, 0.06};
  p.spread = {0.05, 0.04, 0.0, 0.04, 0.06};
  return p;
}

HandPose fist() {
  HandPose p;
  p.curl = {0.85, 0.95, 0.97, 0.97, 0.95};
  return p;
}

HandPose pointing_hand() {
  HandPose p;
  p.curl = {0.6, 0.04, 0.9, 0.92, 0.9};
  return p;
}

HandPose relaxed_hand() {
  HandPose p;
  p.curl = {0.3, 0.32, 0.38, 0.42, 0.46};
  return p;
}

HandPose pinching_hand() {
  HandPose p;
  p.curl = {0.45, 0.42, 0.45, 0.5, 0.55};
  p.pinch = 1.0;
  return p;
}

Eigen::Quaterniond palm_orientation(const Eigen::Vector3d& palm_normal, const Eigen::Vector3d& fingers) {
  // The palm joint: +Y = -normal (out of the back), -Z = fingers.
  const Vector3d y = -palm_normal.normalized();
  return bone_frame(fingers - fingers.dot(y) * y, y);
}

HandFrame synthesize_hand(const HandPose& pose, Side side) {
  HandFrame h;
  h.active = pose.tracked;
  if (!pose.tracked) return h;
  const bool left = side == Side::Left;
  const double s = pose.scale;
  const Quaterniond q = pose.palm_orientation.normalized();
  // Local (right-hand, wrist origin) to world: mirror for the left hand, then place the palm.
  auto place = [&](const Vector3d& local) -> Vector3d {
    Vector3d v = s * (local - kPalm);
    if (left) v.x() = -v.x();
    return pose.palm_position + q * v;
  };
  auto orient = [&](const Quaterniond& local) -> Quaterniond {
    return (q * (left ? mirror(local) : local)).normalized();
  };
  auto set = [&](HandJoint j, const Vector3d& local_pos, const Quaterniond& local_rot, double radius) {
    JointLocation& J = h[j];
    J.position = place(local_pos);
    J.orientation = orient(local_rot);
    J.radius = s * radius;
    J.flags = joint_flags::kAll;
  };

  const Vector3d back(0, 1, 0);
  set(HandJoint::Palm, kPalm, Quaterniond::Identity(), 0.022);
  set(HandJoint::Wrist, Vector3d::Zero(), Quaterniond::Identity(), 0.020);

  static constexpr std::array<double, 5> kRadius{0.011, 0.0095, 0.0085, 0.0078, 0.0070};
  for (int fi = 0; fi < 4; ++fi) {
    const FingerGeometry& g = kFingers[static_cast<std::size_t>(fi)];
    const Finger finger = static_cast<Finger>(fi + 1);
    const double curl = std::clamp(pose.curl[static_cast<std::size_t>(fi + 1)], -0.2, 1.2);
    const double spread = g.rest_spread + g.spread_sign * pose.spread[static_cast<std::size_t>(fi + 1)];
    const Vector3d meta = g.knuckle - g.base;
    set(finger_joint(finger, 0), g.base, bone_frame(meta, back), kRadius[0]);
    // Spread turns the finger about the back normal, flexion about the finger's lateral axis
    // u x f, so it curls towards the palm (-u).
    Vector3d f = AngleAxisd(-spread, back) * meta.normalized();
    Vector3d u = back;
    Vector3d p = g.knuckle;
    for (int k = 0; k < 3; ++k) {
      const Vector3d axis = u.cross(f).normalized();
      const AngleAxisd flex(curl * kFingerFlex[static_cast<std::size_t>(k)], axis);
      f = flex * f;
      u = flex * u;
      set(finger_joint(finger, k + 1), p, bone_frame(f, u), kRadius[static_cast<std::size_t>(k + 1)]);
      p += g.phalanges[static_cast<std::size_t>(k)] * f;
    }
    set(finger_joint(finger, 4), p, bone_frame(f, u), kRadius[4]);
  }

  // The thumb: from its base forward, out to the thumb side and down; curl brings it across
  // the palm (opposition, 30° at the base) and flexes its MCP and IP joints.
  {
    const double curl = std::clamp(pose.curl[0], -0.2, 1.2);
    Vector3d f = Vector3d(-0.62, -0.30, -0.72).normalized();
    f = AngleAxisd(pose.spread[0], back) * f;  // abduction away from the index
    Vector3d u = Vector3d(-0.55, 0.83, 0.0);
    u = (u - u.dot(f) * f).normalized();
    // Opposition: about the palm's forward axis and towards the palm.
    const AngleAxisd opposition(curl * 30 * kDeg, Vector3d(0, 0, -1));
    f = opposition * f;
    u = opposition * u;
    const AngleAxisd across(curl * 25 * kDeg, u.cross(f).normalized());
    f = across * f;
    u = across * u;
    std::array<Vector3d, 4> P;
    std::array<Quaterniond, 4> Q;
    P[0] = kThumbBase;
    Q[0] = bone_frame(f, u);
    Vector3d p = kThumbBase + kThumbBones[0] * f;
    for (int k = 0; k < 2; ++k) {
      const AngleAxisd flex(curl * kThumbFlex[static_cast<std::size_t>(k)], u.cross(f).normalized());
      f = flex * f;
      u = flex * u;
      P[static_cast<std::size_t>(k + 1)] = p;
      Q[static_cast<std::size_t>(k + 1)] = bone_frame(f, u);
      p += kThumbBones[static_cast<std::size_t>(k + 1)] * f;
    }
    P[3] = p;
    Q[3] = Q[2];
    static constexpr std::array<double, 4> kThumbRadius{0.0135, 0.0110, 0.0095, 0.0080};
    for (int k = 0; k < 4; ++k)
      set(finger_joint(Finger::Thumb, k), P[static_cast<std::size_t>(k)], Q[static_cast<std::size_t>(k)],
          kThumbRadius[static_cast<std::size_t>(k)]);
    if (pose.pinch > 0.0) {
      // Pull the thumb tip onto the index tip (8 mm short of its centre, towards the thumb), and
      // the thumb's distal joint half as far.
      const double p01 = std::clamp(pose.pinch, 0.0, 1.0);
      JointLocation& tip = h[HandJoint::ThumbTip];
      JointLocation& distal = h[HandJoint::ThumbDistal];
      const Vector3d itip = h[HandJoint::IndexTip].position;
      Vector3d towards = tip.position - itip;
      towards = towards.norm() > 1e-9 ? Vector3d(towards.normalized()) : Vector3d(q * Vector3d(-1, 0, 0));
      const Vector3d target = itip + 0.008 * s * towards;
      const Vector3d shift = p01 * (target - tip.position);
      tip.position += shift;
      distal.position += 0.5 * shift;
    }
  }
  return h;
}

HandPose interpolate(const HandPose& a, const HandPose& b, double u) {
  HandPose p;
  p.tracked = u < 1.0 ? a.tracked : b.tracked;
  p.palm_position = (1.0 - u) * a.palm_position + u * b.palm_position;
  p.palm_orientation = a.palm_orientation.normalized().slerp(u, b.palm_orientation.normalized());
  for (std::size_t k = 0; k < kFingerCount; ++k) {
    p.curl[k] = (1.0 - u) * a.curl[k] + u * b.curl[k];
    p.spread[k] = (1.0 - u) * a.spread[k] + u * b.spread[k];
  }
  p.pinch = (1.0 - u) * a.pinch + u * b.pinch;
  p.scale = (1.0 - u) * a.scale + u * b.scale;
  return p;
}

double minimum_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

PoseTrack::PoseTrack(const HandPose& start) { keys_.push_back({0.0, start}); }

PoseTrack& PoseTrack::move_to(const HandPose& target, double duration) {
  keys_.push_back({keys_.back().t + std::max(duration, 0.0), target});
  return *this;
}

PoseTrack& PoseTrack::hold(double duration) { return move_to(keys_.back().pose, duration); }

double PoseTrack::duration() const { return keys_.back().t; }

HandPose PoseTrack::at(double t) const {
  if (t <= keys_.front().t) return keys_.front().pose;
  if (t >= keys_.back().t) return keys_.back().pose;
  const auto it = std::upper_bound(keys_.begin(), keys_.end(), t, [](double v, const Key& k) { return v < k.t; });
  const Key& b = *it;
  const Key& a = *(it - 1);
  const double span = b.t - a.t;
  return interpolate(a.pose, b.pose, span > 0.0 ? minimum_jerk((t - a.t) / span) : 1.0);
}

// ---- Random ------------------------------------------------------------------------------------

Random::Random(std::uint64_t seed) {
  for (std::uint64_t& s : s_) {
    seed += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    s = z ^ (z >> 31);
  }
}

std::uint64_t Random::next() {
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Random::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Random::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double Random::normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  double u = 0.0;
  while (u <= 0.0) u = uniform();
  const double v = uniform();
  const double r = std::sqrt(-2.0 * std::log(u));
  spare_ = r * std::sin(2.0 * std::numbers::pi * v);
  have_spare_ = true;
  return r * std::cos(2.0 * std::numbers::pi * v);
}

Eigen::Vector3d Random::unit_vector() {
  for (;;) {
    const Vector3d v(normal(), normal(), normal());
    if (v.norm() > 1e-6) return v.normalized();
  }
}

// ---- Tracking simulator -------------------------------------------------------------------------

TrackingSimulator::TrackingSimulator(const TrackingNoise& noise, std::uint64_t seed) : n_(noise), rng_(seed) {}

void TrackingSimulator::apply(HandFrame& frame, Side side) {
  int& left = dropout_left_[static_cast<std::size_t>(side)];
  if (left == 0 && n_.hand_dropout > 0.0 && rng_.chance(n_.hand_dropout))
    left = 1 + static_cast<int>(rng_.uniform() * std::max(n_.max_dropout_frames, 1));
  if (left > 0) {
    --left;
    frame.active = false;
    for (JointLocation& j : frame.joints) {
      j.position = n_.invalid_position;
      j.flags = 0;
    }
    return;
  }
  if (!frame.active) return;
  const Vector3d whole = n_.hand_sigma * Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
  for (JointLocation& j : frame.joints) {
    if (n_.joint_dropout > 0.0 && rng_.chance(n_.joint_dropout)) {
      j.position = n_.invalid_position;
      j.flags = 0;
      continue;
    }
    j.position += whole + n_.position_sigma * Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
    if (n_.orientation_sigma > 0.0) {
      const Vector3d w = n_.orientation_sigma * Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
      if (w.norm() > 0.0) j.orientation = (AngleAxisd(w.norm(), w.normalized()) * j.orientation).normalized();
    }
    if (n_.untracked > 0.0 && rng_.chance(n_.untracked))
      j.flags &= ~(joint_flags::kPositionTracked | joint_flags::kOrientationTracked);
  }
}

std::vector<TrackingFrame> render_sequence(const PoseFunction& poses, double duration, double rate,
                                           TrackingSimulator* simulator, double t0) {
  std::vector<TrackingFrame> out;
  const auto n = static_cast<std::size_t>(std::floor(duration * rate)) + 1;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate;
    HandPose l, r;
    View v = default_view();
    poses(t, l, r, v);
    TrackingFrame f;
    f.t = t0 + t;
    f.view = v;
    f.left = synthesize_hand(l, Side::Left);
    f.right = synthesize_hand(r, Side::Right);
    if (simulator != nullptr) {
      simulator->apply(f.left, Side::Left);
      simulator->apply(f.right, Side::Right);
    }
    out.push_back(f);
  }
  return out;
}

View default_view() {
  View v;
  v.valid = true;
  v.position = Vector3d(0.0, 1.6, 0.0);
  v.orientation = Quaterniond::Identity();
  // About the combined field of view of current headsets' hand-tracking cameras.
  v.angle_left = -50 * kDeg;
  v.angle_right = 50 * kDeg;
  v.angle_up = 45 * kDeg;
  v.angle_down = -50 * kDeg;
  return v;
}

}  // namespace semcage::gestures
