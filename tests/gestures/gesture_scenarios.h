#pragma once
// Test sequences for the gesture recogniser, built with the synthetic hand generator
// (gestures/synthetic_hand.h): randomised trials of each gesture with known parameters, long
// stretches of everyday non-gesture motion (idle, resting on a desk, typing, waving, reaching,
// talking with the hands, clapping, looking around), and the scoring of the recogniser's events
// against them.

#include <cstdint>
#include <string>
#include <vector>

#include "semcage/core/command.h"
#include "semcage/gestures/gesture_recognizer.h"
#include "semcage/gestures/synthetic_hand.h"

namespace semcage::gestures::test {

/// What a trial performs, and so what the recogniser should report.
struct Expectation {
  GestureKind kind = GestureKind::FingerDrag;
  Side hand = Side::Right;
  bool two_handed = false;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< drag: the index tip's displacement, m
  Eigen::Vector3d a_s = Eigen::Vector3d::UnitX();         ///< rotation: palm-to-palm axis before and after
  Eigen::Vector3d a_e = Eigen::Vector3d::UnitX();
  int scale_direction = 1;                          ///< scaling: +1 grows, -1 shrinks
  double t_arrive = 0.0;                            ///< scaling: s, the hand still in the centre
  double t_leave = 0.0;                             ///< scaling: s, the palm leaves the view
  CommandKind level = CommandKind::NextLevel;       ///< swipe
  double stretch = 1.0;                             ///< stretch: distance ratio of the pinches
  double stretch_d0 = 0.0;                          ///< stretch: their distance at the start, m
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< stretch: the axis between them at the start
  double yaw = 0.0;                                 ///< scene-grab: turn about +Y, radians
  // scene-grab also uses translation (the palms' midpoint), stretch and stretch_d0 (their distance)
};

struct Trial {
  std::string name;
  std::vector<TrackingFrame> frames;
  Expectation expect;
};

/// Tracker noise for one trial: 0.5-3 mm joint jitter, up to 1.5 mm whole-hand jitter, up to
/// 2 % invalid joints, 5 % inferred joints, up to 1 % of frames starting a 1-4 frame dropout.
TrackingNoise random_noise(Random& rng);

/// One randomised trial of a gesture (seeded; the same seed gives the same trial).
Trial make_trial(GestureKind kind, std::uint64_t seed, const GestureOptions& options = {});

/// The everyday activities of NonGestureSession.
enum class Activity { Any, Desk, Idle, Waving, Reaching, Talking, Clapping };

/// Everyday motion that is no gesture, generated frame by frame in constant memory.
class NonGestureSession {
public:
  /// `minutes` of motion at 90 Hz with tracker noise, from `seed`: a random mix of every
  /// activity, or only `only` (both hands; waving and reaching with one hand while the other rests).
  NonGestureSession(double minutes, std::uint64_t seed, Activity only = Activity::Any);
  std::size_t frame_count() const { return n_; }
  /// Frame i (0-based), with noise; call with i increasing.
  const TrackingFrame& frame(std::size_t i);
  /// Which activities were generated (for the report): name and seconds.
  const std::vector<std::pair<std::string, double>>& activities() const { return activities_; }

private:
  struct Script;
  std::size_t n_ = 0;
  double rate_ = 90.0;
  std::vector<PoseTrack> motion_, shape_;  // per hand
  PoseTrack head_;
  TrackingSimulator sim_;
  TrackingFrame frame_;
  std::vector<std::pair<std::string, double>> activities_;
};

/// The events of a whole sequence, as GestureEvent values (commands copied).
std::vector<GestureEvent> run(GestureRecognizer& r, const std::vector<TrackingFrame>& frames);

/// Checks the event protocol (Begin, Update*, End; Trigger alone; End repeats the last Update;
/// every command round-trips through parse_command). Returns "" or what is wrong.
std::string protocol_error(const std::vector<GestureEvent>& events);

/// The score of one trial.
struct TrialScore {
  int engagements = 0;      ///< Begin and Trigger events
  bool recognised = false;  ///< one of them is the expected gesture (and hand)
  bool correct = false;     ///< ... with the right parameters, and there was no other
  double error = 0.0;       ///< drag: m; rotation: radians; scaling: log-factor error in s; stretch: m
  double axis_error = 0.0;  ///< rotation: radians between the end axes; stretch: radians between axes
  std::string why;          ///< for a failure: what went wrong
};
TrialScore score(const Trial& trial, const std::vector<GestureEvent>& events, const GestureOptions& options);

}  // namespace semcage::gestures::test
