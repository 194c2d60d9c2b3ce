// Per-frame cost of the gesture recogniser for two tracked hands (target: <= 0.05 ms), against
// baselines measured in the same run:
//
//   ./build/bench/semcage_gesture_bench --benchmark_min_time=0.5
//
//   BM_CopyFrame          copying one TrackingFrame (both hands, 52 joints): the least any
//                         per-frame consumer of the joints pays
//   BM_OneEuroJoints      the 1€ filter on the 52 joint positions and nothing else
//   BM_HandTrackers       both HandTrackers: filtering (palm pose, joints in the palm frame)
//                         and every hand feature, without the gesture logic
//   BM_GestureRecognizer  GestureRecognizer::update, the whole per-frame work
//
// All run over the same 30 s of synthetic tracking at 90 Hz (every gesture, everyday motion in
// between, 2 mm jitter, 1 % invalid joints, dropouts), generated before timing and replayed in a
// loop with time running on. The recogniser's benchmark also counts heap allocations during the
// timed loop (this program replaces operator new) and fails if there are any: update() must not
// allocate in steady state. At the end the program prints each figure as a ratio to the
// baselines and checks the 0.05 ms target.

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include "semcage/gestures/gesture_recognizer.h"
#include "semcage/gestures/one_euro_filter.h"
#include "semcage/gestures/synthetic_hand.h"

// ---- Counting allocations ---------------------------------------------------------------------

namespace {
std::atomic<long long> g_allocations{0};
}  // namespace

// GCC cannot tell these replacements from the library's and warns that free() meets new.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

using namespace semcage::gestures;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

HandPose at(HandPose shape, const Vector3d& p, const Quaterniond& q = Quaterniond::Identity()) {
  shape.palm_position = p;
  shape.palm_orientation = q;
  return shape;
}

// 30 s of both hands: a drag, a rotation, scaling, swipes, pinches, a stretch, and resting,
// reaching and waving in between.
const std::vector<TrackingFrame>& sequence() {
  static const std::vector<TrackingFrame> frames = [] {
    const Vector3d front(0.05, 1.35, -0.4), side_l(-0.24, 0.85, -0.05), side_r(0.24, 0.85, -0.05);
    const Quaterniond side_q = palm_orientation(Vector3d(1, 0, 0), Vector3d(0, -1, 0));
    PoseTrack l(at(relaxed_hand(), side_l, side_q)), r(at(relaxed_hand(), side_r, side_q));
    auto both_hold = [&](double s) {
      l.hold(s);
      r.hold(s);
    };
    // A drag with the right index.
    r.move_to(at(relaxed_hand(), front), 0.6)
        .move_to(at(pointing_hand(), front), 0.25)
        .hold(0.5)
        .move_to(at(pointing_hand(), front + Vector3d(0.15, 0.05, 0)), 0.7)
        .hold(0.4)
        .move_to(at(open_hand(), front + Vector3d(0.15, 0.05, 0)), 0.3);
    l.hold(r.duration() - l.duration());
    // A rotation: palms facing, turned 40° about +Y, closed.
    const Vector3d c(0, 1.35, -0.45);
    for (int k = 0; k <= 10; ++k) {
      const Eigen::AngleAxisd R(40 * kDeg * k / 10, Vector3d::UnitY());
      const Vector3d a = R * Vector3d::UnitX(), f = R * Vector3d(0, 0.3, -1);
      const double dt = k == 0 ? 0.8 : 0.08;
      l.move_to(at(open_hand(), c - 0.14 * a, palm_orientation(a, f)), dt);
      r.move_to(at(open_hand(), c + 0.14 * a, palm_orientation(-a, f)), dt);
      if (k == 0) both_hold(0.5);
    }
    l.move_to(at(fist(), l.last().palm_position, l.last().palm_orientation), 0.3)
        .move_to(at(relaxed_hand(), side_l, side_q), 0.7);
    r.move_to(at(fist(), r.last().palm_position, r.last().palm_orientation), 0.3)
        .move_to(at(relaxed_hand(), side_r, side_q), 0.7);
    // Scaling with the right hand raised in the middle of the view, then out of it.
    const Quaterniond up_q = palm_orientation(Vector3d(0, 0, -1), Vector3d(0, 1, -0.5));
    r.move_to(at(open_hand(), Vector3d(0, 1.6, -0.45), up_q), 0.7)
        .hold(1.5)
        .move_to(at(fist(), Vector3d(0, 1.6, -0.45), up_q), 0.3)
        .hold(1.0)
        .move_to(at(fist(), Vector3d(0.7, 1.6, -0.3), up_q), 0.4)
        .move_to(at(relaxed_hand(), side_r, side_q), 0.6);
    l.hold(r.duration() - l.duration());
    // Swipes with the left hand, down and up.
    const Vector3d s0(-0.05, 1.45, -0.4);
    l.move_to(at(open_hand(), s0), 0.7)
        .hold(0.3)
        .move_to(at(open_hand(), s0 - Vector3d(0, 0.22, 0)), 0.18)
        .hold(0.3)
        .move_to(at(open_hand(), s0), 0.9)
        .hold(1.2)
        .move_to(at(open_hand(), s0 + Vector3d(0, 0.2, 0)), 0.18)
        .hold(0.4)
        .move_to(at(relaxed_hand(), side_l, side_q), 0.8);
    r.hold(l.duration() - r.duration());
    // Pinches: one select, then a two-hand stretch.
    const Quaterniond ql = palm_orientation(Vector3d(0.5, -1, 0), Vector3d(0.2, 0.2, -1));
    const Quaterniond qr = palm_orientation(Vector3d(-0.5, -1, 0), Vector3d(-0.2, 0.2, -1));
    r.move_to(at(relaxed_hand(), front, qr), 0.6)
        .move_to(at(pinching_hand(), front, qr), 0.2)
        .hold(0.4)
        .move_to(at(relaxed_hand(), front, qr), 0.2)
        .hold(0.5);
    l.move_to(at(relaxed_hand(), Vector3d(-0.2, 1.35, -0.4), ql), 1.9);
    l.move_to(at(pinching_hand(), Vector3d(-0.2, 1.35, -0.4), ql), 0.2)
        .hold(0.5)
        .move_to(at(pinching_hand(), Vector3d(-0.3, 1.35, -0.4), ql), 0.6)
        .hold(0.3)
        .move_to(at(relaxed_hand(), side_l, side_q), 0.8);
    r.move_to(at(pinching_hand(), Vector3d(0.1, 1.35, -0.4), qr), 0.2)
        .hold(0.5)
        .move_to(at(pinching_hand(), Vector3d(0.2, 1.35, -0.4), qr), 0.6)
        .hold(0.3)
        .move_to(at(relaxed_hand(), side_r, side_q), 0.8);
    // Everyday motion to fill the 30 s: resting on the desk, a reach, a wave.
    const Vector3d desk_l(-0.2, 1.13, -0.35), desk_r(0.2, 1.13, -0.35);
    while (std::max(l.duration(), r.duration()) < 30.0) {
      l.move_to(at(relaxed_hand(), desk_l), 0.9)
          .hold(1.5)
          .move_to(at(relaxed_hand(), Vector3d(-0.1, 1.3, -0.55)), 0.8)
          .hold(0.6)
          .move_to(at(relaxed_hand(), desk_l), 0.9);
      HandPose wave = open_hand();
      const Quaterniond fwd = palm_orientation(Vector3d(0, 0, -1), Vector3d(0, 1, 0));
      r.move_to(at(wave, Vector3d(0.2, 1.6, -0.35), fwd), 0.8);
      for (int k = 0; k < 6; ++k) r.move_to(at(wave, Vector3d(k % 2 ? 0.1 : 0.3, 1.6, -0.35), fwd), 0.2);
      r.move_to(at(relaxed_hand(), desk_r), 0.9).hold(1.0);
    }
    TrackingNoise noise;
    noise.position_sigma = 0.002;
    noise.hand_sigma = 0.001;
    noise.orientation_sigma = 0.02;
    noise.joint_dropout = 0.01;
    noise.untracked = 0.05;
    noise.hand_dropout = 0.005;
    TrackingSimulator sim(noise, 2024);
    return render_sequence(
        [&](double t, HandPose& a, HandPose& b, View& v) {
          a = l.at(t);
          b = r.at(t);
          v = default_view();
        },
        30.0, 90.0, &sim);
  }();
  return frames;
}

// Cycles through the sequence with time running on past its end.
struct Replay {
  const std::vector<TrackingFrame>& frames = sequence();
  std::size_t i = 0;
  double lap = 0.0;
  const TrackingFrame& next(double& t) {
    const TrackingFrame& f = frames[i];
    t = f.t + lap;
    if (++i == frames.size()) {
      i = 0;
      lap += frames.back().t + 1.0 / 90.0;
    }
    return f;
  }
};

void BM_CopyFrame(benchmark::State& state) {
  Replay replay;
  TrackingFrame out;
  double t = 0.0;
  for (auto _ : state) {
    out = replay.next(t);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CopyFrame);

void BM_OneEuroJoints(benchmark::State& state) {
  Replay replay;
  std::array<OneEuroFilter, 2 * kJointCount> filters;
  for (OneEuroFilter& f : filters) f.set_parameters(GestureOptions{}.filter);
  double t = 0.0;
  for (auto _ : state) {
    const TrackingFrame& f = replay.next(t);
    for (std::size_t j = 0; j < static_cast<std::size_t>(kJointCount); ++j) {
      benchmark::DoNotOptimize(filters[j].filter(f.left.joints[j].position, t));
      benchmark::DoNotOptimize(filters[kJointCount + j].filter(f.right.joints[j].position, t));
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OneEuroJoints);

void BM_HandTrackers(benchmark::State& state) {
  Replay replay;
  HandTracker left(Side::Left), right(Side::Right);
  double t = 0.0;
  for (auto _ : state) {
    const TrackingFrame& f = replay.next(t);
    benchmark::DoNotOptimize(left.update(f.left, t));
    benchmark::DoNotOptimize(right.update(f.right, t));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HandTrackers);

void BM_GestureRecognizer(benchmark::State& state) {
  Replay replay;
  GestureRecognizer recognizer;
  double t = 0.0;
  long long events = 0;
  // One pass first, so what is measured is the steady state.
  for (std::size_t k = 0; k < replay.frames.size(); ++k) {
    const TrackingFrame& f = replay.next(t);
    recognizer.set_view(f.view);
    recognizer.update(f.left, f.right, t);
  }
  const long long allocations_before = g_allocations.load();
  for (auto _ : state) {
    const TrackingFrame& f = replay.next(t);
    recognizer.set_view(f.view);
    events += static_cast<long long>(recognizer.update(f.left, f.right, t).size());
  }
  const long long allocations = g_allocations.load() - allocations_before;
  state.SetItemsProcessed(state.iterations());
  state.counters["allocations_per_frame"] = static_cast<double>(allocations) / static_cast<double>(state.iterations());
  state.counters["events_per_s_of_tracking"] =
      90.0 * static_cast<double>(events) / static_cast<double>(state.iterations());
  if (allocations != 0) state.SkipWithError("GestureRecognizer::update allocated in steady state");
}
BENCHMARK(BM_GestureRecognizer);

// Keeps every run's CPU time per iteration (ns) for the ratios at the end: the work is single
// threaded, and CPU time is what stays put when other processes share the machine.
class RatioReporter : public benchmark::ConsoleReporter {
public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (!r.error_occurred && r.run_type == Run::RT_Iteration)
        ns_[r.benchmark_name()] = r.GetAdjustedCPUTime() * to_ns(r.time_unit);
  }
  const std::map<std::string, double>& ns() const { return ns_; }

private:
  static double to_ns(benchmark::TimeUnit u) {
    switch (u) {
      case benchmark::kSecond:
        return 1e9;
      case benchmark::kMillisecond:
        return 1e6;
      case benchmark::kMicrosecond:
        return 1e3;
      default:
        return 1.0;
    }
  }
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  sequence();  // generate before timing
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const auto& ns = reporter.ns();
  const auto get = [&](const char* name) {
    const auto it = ns.find(name);
    return it == ns.end() ? 0.0 : it->second;
  };
  const double copy = get("BM_CopyFrame"), euro = get("BM_OneEuroJoints"), trackers = get("BM_HandTrackers"),
               full = get("BM_GestureRecognizer");
  if (full > 0.0) {
    std::printf("\nper frame, two hands (CPU time): recogniser %.2f us", full / 1e3);
    if (euro > 0.0) std::printf(" = %.1f x the 1€ filtering alone (%.2f us)", full / euro, euro / 1e3);
    if (copy > 0.0) std::printf(", %.1f x a frame copy (%.3f us)", full / copy, copy / 1e3);
    if (trackers > 0.0) std::printf("; the hand trackers are %.0f %% of it", 100.0 * trackers / full);
    std::printf("\ntarget <= 50 us per frame: %s (%.1f %% of it)\n", full <= 50e3 ? "met" : "MISSED",
                100.0 * full / 50e3);
    return full <= 50e3 ? 0 : 1;
  }
  return 0;
}
