// Frame time of the shared renderer for the seed teapot at 1280x720, offscreen under whatever GL
// the machine has (Mesa llvmpipe on the CI machine), beside two baselines measured in the same
// run: an empty frame (clear only) and the same frame with nothing changed since the last one.
//   ./build/bench/semcage_render_bench                              # samples as the editor picks them
//   SEMCAGE_BENCH_SAMPLES=4 ./build/bench/semcage_render_bench     # 4x multisampling
// Each iteration ends with glFinish, so the time is the frame's, not the time to queue it.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <memory>

#include "semcage/io/project.h"
#include "semcage/render_gl/headless.h"
#include "semcage/render_gl/session_renderer.h"
#include "semcage/view/camera.h"

namespace {

using namespace semcage;

constexpr int kW = 1280, kH = 720;

struct Fixture {
  render::HeadlessContext context;
  io::Project project;
  std::unique_ptr<EditSession> session;
  std::unique_ptr<render::SessionRenderer> renderer;
  std::unique_ptr<render::OffscreenTarget> target;
  view::OrbitCamera camera;
  int samples = 0;
  Fixture() {
    const std::string seed = SEMCAGE_SEED_DIR;
    project = io::load_project({seed + "/teapot.obj", seed + "/teapot_cage.obj", seed + "/teapot.triant", ""});
    session = io::make_session(project);
    session->apply(parse_command("select part Spout"));
    renderer = std::make_unique<render::SessionRenderer>(*session);
    // As the editor's window: 4x multisampling on a GPU, none in software; or SEMCAGE_BENCH_SAMPLES.
    const char* env = std::getenv("SEMCAGE_BENCH_SAMPLES");
    samples = env != nullptr ? std::atoi(env) : (render::software_renderer() ? 0 : 4);
    target = std::make_unique<render::OffscreenTarget>(kW, kH, samples);
    camera.frame(project.mesh.V);
    draw();  // llvmpipe compiles shaders on first use: keep that out of the timings
  }
  void draw() {
    renderer->draw(target->target(), render::to_float(camera.view()),
                   render::to_float(camera.projection(double(kW) / kH)));
    glFinish();
  }
};

Fixture* fixture(benchmark::State& state) {
  if (!std::filesystem::exists(std::string(SEMCAGE_SEED_DIR) + "/teapot.obj")) {
    state.SkipWithError("seed data not found at " SEMCAGE_SEED_DIR);
    return nullptr;
  }
  static Fixture f;
  return &f;
}

void BM_EmptyFrame(benchmark::State& state) {
  Fixture* f = fixture(state);
  if (!f) return;
  for (auto _ : state) {
    glBindFramebuffer(GL_FRAMEBUFFER, f->target->target().framebuffer);
    glViewport(0, 0, kW, kH);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glFinish();
  }
}
BENCHMARK(BM_EmptyFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TeapotFrame(benchmark::State& state) {
  Fixture* f = fixture(state);
  if (!f) return;
  for (auto _ : state) f->draw();
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TeapotFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// The model alone (no cage, no control points): what the rest of the frame costs on top.
void BM_TeapotMeshOnlyFrame(benchmark::State& state) {
  Fixture* f = fixture(state);
  if (!f) return;
  f->renderer->options.show_cage = f->renderer->options.show_control_points = false;
  for (auto _ : state) f->draw();
  f->renderer->options.show_cage = f->renderer->options.show_control_points = true;
}
BENCHMARK(BM_TeapotMeshOnlyFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// An editing frame as a drag or gesture makes it: the selection's edit previewed (O(#V)), so
// the mesh, normals and cage are uploaded again.
void BM_TeapotEditFrame(benchmark::State& state) {
  Fixture* f = fixture(state);
  if (!f) return;
  double k = 0.0;
  char buf[64];
  for (auto _ : state) {
    k += 1e-4;
    std::snprintf(buf, sizeof buf, "translate %.6f 0 0", k);
    f->session->preview(parse_command(buf));
    f->renderer->sync(*f->session);
    f->draw();
  }
  f->session->cancel_preview();
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["samples"] = f->samples;
}
BENCHMARK(BM_TeapotEditFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
