// Precision and recall of the gesture recogniser on randomised synthetic trials with tracker
// noise and dropouts, and its false engagements over more than ten minutes of everyday motion.
// Targets (issue 5): >= 97 % of gestures recognised with the right parameters (translation
// within 5 mm of the index tip's displacement, rotation angle within 3°), <= 1 false engagement
// per 10 minutes of non-gesture motion. The figures are printed for docs/gestures.md.

#include <gtest/gtest.h>

#include <chrono>
#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <map>

#include "gesture_scenarios.h"

namespace semcage::gestures {
namespace {

constexpr int kTrials = 100;  // per gesture

// The seeds of the trials and of the everyday motion: 1000 unless SEMCAGE_GESTURE_SEED says
// otherwise, so other draws can be checked without editing the test (docs/gestures.md).
std::uint64_t seed_base() {
  const char* s = std::getenv("SEMCAGE_GESTURE_SEED");
  return s != nullptr ? std::strtoull(s, nullptr, 10) : 1000;
}
double nongesture_minutes() {
  const char* s = std::getenv("SEMCAGE_NONGESTURE_MINUTES");
  return s != nullptr ? std::max(10.0, std::strtod(s, nullptr)) : 12.0;
}

struct Tally {
  int trials = 0, recognised = 0, correct = 0, engagements = 0;
  double worst_error = 0.0, worst_axis = 0.0, sum_error = 0.0;
};

TEST(GestureAccuracy, EveryGestureWithNoiseAndDropouts) {
  const GestureOptions options;
  const auto start = std::chrono::steady_clock::now();
  std::size_t frames = 0;
  std::map<GestureKind, Tally> tally;
  for (int k = 0; k < kGestureKindCount; ++k) {
    const auto kind = static_cast<GestureKind>(k);
    Tally& t = tally[kind];
    for (int i = 0; i < kTrials; ++i) {
      const test::Trial trial = test::make_trial(kind, seed_base() + static_cast<std::uint64_t>(i), options);
      GestureRecognizer r(options);
      const std::vector<GestureEvent> events = test::run(r, trial.frames);
      frames += trial.frames.size();
      const std::string protocol = test::protocol_error(events);
      EXPECT_EQ(protocol, "") << trial.name;
      const test::TrialScore s = test::score(trial, events, options);
      ++t.trials;
      t.recognised += s.recognised;
      t.correct += s.correct && protocol.empty();
      t.engagements += s.engagements;
      t.worst_error = std::max(t.worst_error, s.error);
      t.worst_axis = std::max(t.worst_axis, s.axis_error);
      t.sum_error += s.error;
      if (!s.correct) std::printf("  miss %s: %s\n", trial.name.c_str(), s.why.c_str());
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "\n| gesture | trials | recognised | right parameters (recall) | precision | mean error | worst error |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  int all = 0, all_correct = 0;
  for (const auto& [kind, t] : tally) {
    const double recall = double(t.correct) / t.trials;
    const double precision = t.engagements > 0 ? double(t.correct) / t.engagements : 1.0;
    char err[64] = "-", worst[64] = "-";
    const double mean = t.sum_error / t.trials;
    switch (kind) {
      case GestureKind::FingerDrag:
        std::snprintf(err, sizeof err, "%.2f mm", 1e3 * mean);
        std::snprintf(worst, sizeof worst, "%.2f mm", 1e3 * t.worst_error);
        break;
      case GestureKind::Rotation:
        std::snprintf(err, sizeof err, "%.2f°", mean * 180 / 3.14159265);
        std::snprintf(worst, sizeof worst, "%.2f° (end axis %.2f°)", t.worst_error * 180 / 3.14159265,
                      t.worst_axis * 180 / 3.14159265);
        break;
      case GestureKind::Scaling:
        std::snprintf(err, sizeof err, "%.3f s", mean);
        std::snprintf(worst, sizeof worst, "%.3f s of scaling", t.worst_error);
        break;
      case GestureKind::Stretch:
        std::snprintf(err, sizeof err, "%.2f mm", 1e3 * mean);
        std::snprintf(worst, sizeof worst, "%.2f mm (axis %.2f°)", 1e3 * t.worst_error,
                      t.worst_axis * 180 / 3.14159265);
        break;
      case GestureKind::SceneGrab:
        std::snprintf(err, sizeof err, "%.2f mm", 1e3 * mean);
        std::snprintf(worst, sizeof worst, "%.2f mm (turn %.2f°)", 1e3 * t.worst_error,
                      t.worst_axis * 180 / 3.14159265);
        break;
      default:
        break;
    }
    std::printf("| %s | %d | %d | %d (%.1f %%) | %.1f %% | %s | %s |\n", std::string(gesture_name(kind)).c_str(),
                t.trials, t.recognised, t.correct, 100 * recall, 100 * precision, err, worst);
    all += t.trials;
    all_correct += t.correct;
    EXPECT_GE(recall, 0.97) << gesture_name(kind);
    EXPECT_GE(precision, 0.97) << gesture_name(kind);
  }
  std::printf("all: %d of %d (%.1f %%); %zu frames (%.0f s of tracking) in %.2f s\n\n", all_correct, all,
              100.0 * all_correct / all, frames, frames / 90.0, seconds);
  EXPECT_GE(double(all_correct) / all, 0.97);
}

TEST(GestureAccuracy, FalseEngagementsInTwelveMinutesOfEverydayMotion) {
  const double minutes = nongesture_minutes();
  const auto start = std::chrono::steady_clock::now();
  test::NonGestureSession session(minutes, seed_base() * 4 + 242);
  GestureRecognizer r;
  int false_engagements = 0;
  for (std::size_t i = 0; i < session.frame_count(); ++i) {
    for (const GestureEvent& e : r.update(session.frame(i))) {
      if (!e.acknowledge()) continue;
      ++false_engagements;
      std::printf("  false engagement: %s\n", describe(e).c_str());
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("\nnon-gesture motion: %.1f min (%zu frames at 90 Hz) in %.2f s:", minutes, session.frame_count(),
              seconds);
  for (const auto& [what, s] : session.activities()) std::printf(" %s %.0f s;", what.c_str(), s);
  std::printf("\nfalse engagements: %d (%.2f per 10 minutes)\n\n", false_engagements,
              false_engagements * 10.0 / minutes);
  EXPECT_LE(false_engagements * 10.0 / minutes, 1.0);
}

}  // namespace
}  // namespace semcage::gestures

namespace semcage::gestures {
namespace {

// A look inside one trial, for tuning: SEMCAGE_TRIAL="stretch 1079" ./semcage_tests
// --gtest_also_run_disabled_tests --gtest_filter='GestureAccuracy.DISABLED_Trace'
TEST(GestureAccuracy, DISABLED_Trace) {
  const char* spec = std::getenv("SEMCAGE_TRIAL");
  if (spec == nullptr) GTEST_SKIP() << "set SEMCAGE_TRIAL=\"<gesture> <seed>\"";
  char name[32] = {};
  unsigned long long seed = 0;
  ASSERT_EQ(std::sscanf(spec, "%31s %llu", name, &seed), 2);
  int kind = -1;
  for (int k = 0; k < kGestureKindCount; ++k)
    if (gesture_name(static_cast<GestureKind>(k)) == name) kind = k;
  ASSERT_GE(kind, 0);
  const GestureOptions options;
  const test::Trial trial = test::make_trial(static_cast<GestureKind>(kind), seed, options);
  GestureRecognizer r(options);
  for (const TrackingFrame& f : trial.frames) {
    const auto events = r.update(f);
    std::printf("%.3f", f.t);
    for (int s = 0; s < 2; ++s) {
      const HandFeatures& h = r.hand(static_cast<Side>(s));
      std::printf(" | %c%s", s ? 'R' : 'L', h.present ? "" : " lost");
      for (const FingerState& fs : h.fingers)
        std::printf(" %.2f%c", fs.curl, fs.extended ? 'e' : fs.curled ? 'c' : '.');
      std::printf(" %s%s%s%s%s%s pinch %.3f%s palm %.3f %.3f %.3f v %.2f %.2f %.2f centre %.0f", h.open ? "O" : "-",
                  h.fist ? "F" : "-", h.pointing ? "P" : "-", h.still ? "S" : "-", h.palm_down ? "D" : "-",
                  h.raised ? "R" : "-", h.pinch_distance, h.pinching ? "*" : "", h.palm_position.x(),
                  h.palm_position.y(), h.palm_position.z(), h.palm_velocity.x(), h.palm_velocity.y(),
                  h.palm_velocity.z(), r.view().angle_from_centre(h.palm_position) * 180 / 3.14159265);
    }
    std::printf(" | facing %.3f\n", r.palms_facing());
    for (const GestureEvent& e : events) std::printf("  EVENT %s\n", describe(e).c_str());
  }
}

}  // namespace
}  // namespace semcage::gestures

namespace semcage::gestures {
namespace {

// The same for everyday motion: SEMCAGE_EVERYDAY="<seed> <from s> <to s>" (the session of
// FalseEngagements... uses seed 4 * SEMCAGE_GESTURE_SEED + 242).
TEST(GestureAccuracy, DISABLED_TraceEveryday) {
  const char* spec = std::getenv("SEMCAGE_EVERYDAY");
  if (spec == nullptr) GTEST_SKIP() << "set SEMCAGE_EVERYDAY=\"<seed> <from> <to>\"";
  unsigned long long seed = 0;
  double from = 0, to = 0;
  ASSERT_EQ(std::sscanf(spec, "%llu %lf %lf", &seed, &from, &to), 3);
  test::NonGestureSession session(std::max(to / 60.0 + 0.1, 1.0), seed);
  GestureRecognizer r;
  for (std::size_t i = 0; i < session.frame_count(); ++i) {
    const TrackingFrame& f = session.frame(i);
    const auto events = r.update(f);
    if (f.t < from || f.t > to) continue;
    std::printf("%.3f", f.t);
    for (int s = 0; s < 2; ++s) {
      const HandFeatures& h = r.hand(static_cast<Side>(s));
      std::printf(" | %c%s", s ? 'R' : 'L', h.present ? "" : " lost");
      for (const FingerState& fs : h.fingers)
        std::printf(" %.2f%c", fs.curl, fs.extended ? 'e' : fs.curled ? 'c' : '.');
      std::printf(" %s%s%s%s%s%s pinch %.3f%s palm %.3f %.3f %.3f v %.2f %.2f %.2f centre %.0f", h.open ? "O" : "-",
                  h.fist ? "F" : "-", h.pointing ? "P" : "-", h.still ? "S" : "-", h.palm_down ? "D" : "-",
                  h.raised ? "R" : "-", h.pinch_distance, h.pinching ? "*" : "", h.palm_position.x(),
                  h.palm_position.y(), h.palm_position.z(), h.palm_velocity.x(), h.palm_velocity.y(),
                  h.palm_velocity.z(), r.view().angle_from_centre(h.palm_position) * 180 / 3.14159265);
    }
    std::printf(" | facing %.3f\n", r.palms_facing());
    for (const GestureEvent& e : events) std::printf("  EVENT %s\n", describe(e).c_str());
  }
}

}  // namespace
}  // namespace semcage::gestures
