// Frame time of the shared renderer for the seed teapot at 1280x720, offscreen under whatever GL
// the machine has (Mesa llvmpipe on the CI machine), beside two baselines measured in the same
// run: an empty frame (clear only) and the same frame with nothing changed since the last one.
//   ./build/bench/semcage_render_bench
// Each iteration ends with glFinish, so the time is the frame's, not the time to queue it.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "io/project.h"
#include "render_gl/headless.h"
#include "render_gl/session_renderer.h"
#include "view/camera.h"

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
  Fixture() {
    const std::string seed = SEMCAGE_SEED_DIR;
    project = io::load_project({seed + "/teapot.obj", seed + "/teapot_cage.obj", seed + "/teapot.triant", ""});
    session = std::make_unique<EditSession>(project.mesh, project.cage, project.weights.W, project.parts);
    session->apply(parse_command("select part Spout"));
    renderer = std::make_unique<render::SessionRenderer>(*session);
    target = std::make_unique<render::OffscreenTarget>(kW, kH);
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

// An editing frame: the selection moves, so the mesh, normals and cage are uploaded again.
void BM_TeapotEditFrame(benchmark::State& state) {
  Fixture* f = fixture(state);
  if (!f) return;
  double sign = 1;
  for (auto _ : state) {
    f->session->apply(parse_command(sign > 0 ? "translate 0.001 0 0" : "undo"));
    sign = -sign;
    f->renderer->sync(*f->session);
    f->draw();
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TeapotEditFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
