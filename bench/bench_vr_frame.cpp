// The VR app's per-frame CPU time (issue 6), without a runtime: one frame of semcage-vr's Scene
// as the OpenXR loop runs it -- track (gaze hover, gesture recogniser, edit preview), prepare_draw
// (uploads of what changed) and both eyes drawn -- on the scripted demo session (pinch select,
// finger-drag, two-hand rotation), looping. Measured against the same frames with tracking only
// and with drawing only, in the same run, and reported against the 11.1 ms of a 90 Hz frame.
//
//   ./build/bench/semcage_vr_bench                        (the bundled critter, eyes of 640x480)
//   ./build/bench/semcage_vr_bench --benchmark_filter=seed (the authors' hand, when present)
//
// CPU time is the process's (benchmark's default), which under Mesa's llvmpipe includes its
// rasteriser threads: on a GPU the draw part is the driver's CPU side only, far less.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "semcage/gestures/demo_sequences.h"
#include "semcage/render_gl/headless.h"
#include "scene.h"
#include "xr_convert.h"

namespace {

using namespace semcage;

struct Rig {
  render::HeadlessContext context;
  std::unique_ptr<vr::Scene> scene;
  std::unique_ptr<render::OffscreenTarget> eyes[2];
  std::vector<gestures::TrackingFrame> frames;
  std::size_t next = 0;
  double offset = 0.0;  ///< added to the stream's times on each loop: time only advances
  gestures::TrackingFrame current;

  Rig(const io::ProjectPaths& paths, int w, int h) {
    vr::SceneOptions o;
    o.paths = paths;
    o.sound = false;
    scene = std::make_unique<vr::Scene>(o);
    scene->start_rendering();
    for (auto& e : eyes) e = std::make_unique<render::OffscreenTarget>(w, h, 0);
    frames = gestures::demo_session().frames;
  }
  ~Rig() { scene->stop_rendering(); }

  const gestures::TrackingFrame& frame() {
    if (next == frames.size()) {  // the demo again, from an unedited model
      next = 0;
      offset += frames.back().t - frames.front().t + 1.0;
      scene->stop_gestures();
      while (scene->session().history_position() > 0) scene->session().apply(parse_command("undo"));
    }
    current = frames[next++];
    current.t += offset;
    return current;
  }
  void track() { scene->track(frame()); }
  void draw() {
    const gestures::TrackingFrame& f = current;
    scene->prepare_draw();
    XrFovf fov{static_cast<float>(-f.view.angle_left), static_cast<float>(f.view.angle_right),
               static_cast<float>(f.view.angle_up), static_cast<float>(-f.view.angle_down)};
    for (int k = 0; k < 2; ++k) {
      XrPosef pose;
      const Eigen::Vector3d p = f.view.position + f.view.orientation * Eigen::Vector3d((k == 0 ? -0.032 : 0.032), 0, 0);
      pose.position = {float(p.x()), float(p.y()), float(p.z())};
      pose.orientation = {float(f.view.orientation.x()), float(f.view.orientation.y()), float(f.view.orientation.z()),
                          float(f.view.orientation.w())};
      scene->draw(eyes[k]->target(), vr::eye_view_matrix(pose), vr::projection_from_fov(fov, 0.05, 100.0));
    }
    glFinish();  // the frame's work is done when the image is, as xrEndFrame would need
  }
};

io::ProjectPaths critter() {
  const std::string d = SEMCAGE_SAMPLE_DIR;
  return {d + "/critter.off", d + "/critter_cage.off", d + "/critter.triant", ""};
}

void run(benchmark::State& state, const io::ProjectPaths& paths, bool track, bool draw) {
  if (!std::filesystem::exists(paths.mesh)) {
    state.SkipWithError(("not found: " + paths.mesh).c_str());
    return;
  }
  Rig rig(paths, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  rig.frame();
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (track)
      rig.track();
    else
      rig.frame();  // the same frames, untracked
    if (draw) rig.draw();
  }
  // Wall time per frame as a share of the 11.1 ms of a 90 Hz frame.
  const double per_frame = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
                           static_cast<double>(state.iterations());
  state.counters["pct_of_90hz_frame"] = 100.0 * per_frame / (1.0 / 90.0);
}

void BM_VrFrame(benchmark::State& s) { run(s, critter(), true, true); }
void BM_VrTrackOnly(benchmark::State& s) { run(s, critter(), true, false); }
void BM_VrDrawOnly(benchmark::State& s) { run(s, critter(), false, true); }
void BM_VrFrame_seed_hand(benchmark::State& s) {
  const std::string d = SEMCAGE_SEED_DIR;
  run(s, {d + "/hand.obj", d + "/hand_cage.obj", d + "/hand.triant", ""}, true, true);
}

}  // namespace

BENCHMARK(BM_VrFrame)->Args({640, 480})->Args({48, 36})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VrTrackOnly)->Args({640, 480})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VrDrawOnly)->Args({640, 480})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VrFrame_seed_hand)->Args({640, 480})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
