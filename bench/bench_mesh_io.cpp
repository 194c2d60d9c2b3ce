// Loading and saving a 1M-triangle mesh as glTF (.glb, through tinygltf and semcage's flattening
// and writing, checks included) against the same geometry as binary PLY (semcage's own reader
// and writer, the fastest format it has), measured alternately in the same run and reported as
// their ratio (target: glTF within 2x of PLY).
//   ./build/bench/semcage_io_bench

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "bench_support.h"
#include "semcage/io/mesh_io.h"

namespace {

using namespace semcage;

struct Files {
  Mesh mesh;
  std::string ply, glb;
};

// A 500,000-vertex, 1,000,000-triangle torus, written once as binary PLY and as a .glb.
const Files& files() {
  static const Files f = [] {
    Files out;
    out.mesh = bench::torus(1000, 500, 1.0, 0.3, 0.03, 0.37);
    const auto dir = std::filesystem::temp_directory_path() / "semcage_io_bench";
    std::filesystem::create_directories(dir);
    out.ply = (dir / "torus.ply").string();
    out.glb = (dir / "torus.glb").string();
    io::write_mesh(out.ply, out.mesh);
    io::write_mesh(out.glb, out.mesh);
    return out;
  }();
  return f;
}

void report(benchmark::State& state, double ply_s, double gltf_s) {
  const double n = static_cast<double>(state.iterations());
  state.counters["ply_ms"] = 1e3 * ply_s / n;
  state.counters["gltf_ms"] = 1e3 * gltf_s / n;
  state.counters["gltf_over_ply"] = gltf_s / ply_s;
  state.counters["triangles"] = static_cast<double>(files().mesh.F.rows());
}

void BM_LoadGlbVsPly(benchmark::State& state) {
  const Files& f = files();
  double ply_s = 0, gltf_s = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(io::read_mesh(f.ply));
    ply_s += bench::seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    io::MeshSource source;
    benchmark::DoNotOptimize(io::read_mesh(f.glb, nullptr, &source));
    gltf_s += bench::seconds_since(t0);
  }
  report(state, ply_s, gltf_s);
}
BENCHMARK(BM_LoadGlbVsPly)->Unit(benchmark::kMillisecond)->Iterations(5);

// Saving an edit: the glTF is written from the asset it was read from (its accessors rewritten,
// bounds recomputed), the PLY from the mesh.
void BM_SaveGlbVsPly(benchmark::State& state) {
  const Files& f = files();
  io::MeshSource source;
  Mesh edited = io::read_mesh(f.glb, nullptr, &source);
  edited.V *= 1.1;
  const auto dir = std::filesystem::temp_directory_path() / "semcage_io_bench";
  double ply_s = 0, gltf_s = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    io::write_mesh((dir / "out.ply").string(), edited);
    ply_s += bench::seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    io::write_mesh((dir / "out.glb").string(), edited, source);
    gltf_s += bench::seconds_since(t0);
  }
  report(state, ply_s, gltf_s);
}
BENCHMARK(BM_SaveGlbVsPly)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
