#pragma once
// Synthetic tracked hands, for tests, benchmarks and demos without a tracker: a kinematic hand
// skeleton posed by palm pose, per-finger curl and spread and a pinch, written out as the 26
// XR_EXT_hand_tracking joints; pose tracks eased between key poses; and a tracking simulator
// that adds jitter, invalid joints and whole-hand dropouts, deterministically from a seed.
//
// The skeleton is an adult hand of medium size (wrist to middle tip 0.19 m at scale 1). Curl c
// of a finger flexes its MCP, PIP and DIP joints by c x (85°, 100°, 65°) and of the thumb its
// MCP and IP by c x (50°, 70°), with a little opposition at its base: the same full flexion
// hand_features.h divides by, so a measured curl reads back close to the posed one. A pinch p
// pulls the thumb tip (and, by half as much, its distal joint) towards the index tip; bone
// lengths are not kept exactly during a pinch, which the recogniser does not look at.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "semcage/gestures/hand.h"

namespace semcage::gestures {

/// A hand pose. Finger arrays are thumb, index, middle, ring, little.
struct HandPose {
  bool tracked = true;                              ///< false: the frame's hand is inactive
  Eigen::Vector3d palm_position{0.0, 1.25, -0.35};  ///< m, world
  /// The palm joint's orientation (hand.h): -Z towards the fingers, +Y out of the back. Identity
  /// is a hand held flat, palm down, fingers pointing forward (-Z).
  Eigen::Quaterniond palm_orientation = Eigen::Quaterniond::Identity();
  std::array<double, kFingerCount> curl{};    ///< 0 straight .. 1 fully curled
  std::array<double, kFingerCount> spread{};  ///< radians added to the rest spread, away from the middle finger
  double pinch = 0.0;                         ///< 0 .. 1: thumb tip pulled onto the index tip
  double scale = 1.0;                         ///< hand size (0.85 small .. 1.15 large)
};

/// Common poses; all at the default palm pose.
HandPose open_hand();      ///< fingers straight and a little spread
HandPose fist();           ///< every finger curled, thumb over them
HandPose pointing_hand();  ///< index straight, the others curled
HandPose relaxed_hand();   ///< the hand at rest: fingers half curled (0.3-0.5)
HandPose pinching_hand();  ///< thumb and index tips together, the others relaxed

/// Orientation of a palm whose normal (out of the palm) is `palm_normal` and whose fingers
/// point along `fingers` (made perpendicular to the normal). Both need not be unit.
Eigen::Quaterniond palm_orientation(const Eigen::Vector3d& palm_normal, const Eigen::Vector3d& fingers);

/// The 26 joints of a hand in a pose: positions, orientations (XR conventions), radii, all
/// flags set (or an inactive frame when the pose is not tracked).
HandFrame synthesize_hand(const HandPose& pose, Side side);

/// Linear in positions, curls, spreads, pinch and scale; spherical in orientation; `tracked`
/// is a's until u reaches 1.
HandPose interpolate(const HandPose& a, const HandPose& b, double u);

/// The minimum-jerk profile 10u^3 - 15u^4 + 6u^5 (Flash & Hogan 1985): how people move between
/// two points, with zero speed and acceleration at both ends.
double minimum_jerk(double u);

/// A hand's motion: key poses joined by minimum-jerk moves and holds.
class PoseTrack {
public:
  /// A track that begins at `start` at time 0.
  explicit PoseTrack(const HandPose& start = HandPose{});
  /// Moves to `target` over `duration` seconds.
  PoseTrack& move_to(const HandPose& target, double duration);
  /// Stays for `duration` seconds.
  PoseTrack& hold(double duration);
  /// The pose at time t (s from the track's start; clamped to its ends).
  HandPose at(double t) const;
  double duration() const;                                    ///< s, to the last key
  const HandPose& last() const { return keys_.back().pose; }  ///< the last key's pose

private:
  struct Key {
    double t;
    HandPose pose;
  };
  std::vector<Key> keys_;
};

/// A small deterministic PRNG (xoshiro256**, seeded by splitmix64) with uniform and normal
/// draws, so sequences are the same on every platform and standard library.
class Random {
public:
  /// The same seed gives the same draws everywhere.
  explicit Random(std::uint64_t seed = 1);
  std::uint64_t next();                            ///< 64 random bits
  double uniform();                                ///< [0, 1)
  double uniform(double lo, double hi);            ///< [lo, hi)
  double normal();                                 ///< N(0, 1), Box-Muller
  bool chance(double p) { return uniform() < p; }  ///< true with probability p
  Eigen::Vector3d unit_vector();                   ///< uniform on the unit sphere

private:
  std::array<std::uint64_t, 4> s_{};
  bool have_spare_ = false;
  double spare_ = 0.0;
};

/// Tracker imperfections.
struct TrackingNoise {
  double position_sigma = 0.0;     ///< m: independent jitter of every joint, every frame
  double hand_sigma = 0.0;         ///< m: jitter of the whole hand, every frame
  double orientation_sigma = 0.0;  ///< radians: rotation jitter of every joint
  double joint_dropout = 0.0;      ///< probability that a joint is invalid in a frame
  double untracked = 0.0;          ///< probability that a valid joint is only inferred
  double hand_dropout = 0.0;       ///< probability per frame that the hand is lost ...
  int max_dropout_frames = 4;      ///< ... for 1 .. this many frames
  /// Where invalid joints are put: runtimes leave garbage there, and nothing may read it.
  Eigen::Vector3d invalid_position{1e3, -1e3, 1e3};
};

/// Applies TrackingNoise to clean frames, one hand at a time, deterministically from a seed.
class TrackingSimulator {
public:
  /// The same noise, seed and frames give the same output.
  TrackingSimulator(const TrackingNoise& noise, std::uint64_t seed);
  /// Perturbs `frame`, the hand `side` of the current frame (call once per hand per frame).
  void apply(HandFrame& frame, Side side);
  Random& random() { return rng_; }  ///< its generator, for draws in step with it

private:
  TrackingNoise n_;
  Random rng_;
  std::array<int, 2> dropout_left_{};
};

/// What a sequence needs at each time: both hand poses and the view.
using PoseFunction = std::function<void(double t, HandPose& left, HandPose& right, View& view)>;

/// Frames at `rate` Hz for `duration` seconds from t0 (the first at t0), perturbed by
/// `simulator` when given.
std::vector<TrackingFrame> render_sequence(const PoseFunction& poses, double duration, double rate = 90.0,
                                           TrackingSimulator* simulator = nullptr, double t0 = 0.0);

/// A view from eye height 1.6 m at the origin, looking along -Z, with Quest-like half-angles.
View default_view();

}  // namespace semcage::gestures
