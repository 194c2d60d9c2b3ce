// Per-frame cost of an interactive edit (issue 8): the selection's affine map through
// SelectionDeformer (O(#V)) against, in the same run,
//   - the memory-bandwidth floor: the bytes it reads and writes divided by the bandwidth of a
//     STREAM-like triad (a = b + s c on arrays far larger than the caches) on the same threads;
//   - the paper's per-frame work, the dense product V = W C' (W stored as float, 4 bytes an
//     entry, to keep 1M x 1K at 4 GB; double would be 8 GB).
// Weights are synthetic (rows summing to 1): the costs depend only on the sizes.
//
//   ./build/bench/semcage_edit_bench                                   # 100K x 1K and 1M x 1K
//   ./build/bench/semcage_edit_bench --benchmark_filter='vertices:100000/'   # the small size only
// Counters: ms_frame (the deformer), floor_ms, x_floor (ms_frame / floor_ms, target <= 1.5),
// dense_ms, x_dense (dense_ms / ms_frame, target >= 50), GBps (the triad's bandwidth).
//
// BM_GreenPreview: one preview frame of a selection edited with Green coordinates (the session's
// per-frame path: the selection's affine map for phi, the terms of the faces touching the
// selection for psi) against the full product phi C' + psi (s N(C')) on the same cage, in the
// same run: ms_frame, full_ms, x_full (full_ms / ms_frame). A bumpy torus of 10K vertices in a
// torus cage of 200 vertices and 400 faces; `selected` consecutive cage vertices move.
//   ./build/bench/semcage_edit_bench --benchmark_filter=BM_GreenPreview
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <chrono>
#include <random>
#include <vector>

#include "bench_support.h"
#include "semcage/core/command.h"
#include "semcage/core/edit_session.h"
#include "semcage/core/green_coordinates.h"
#include "core/parallel.h"
#include "semcage/core/selection_deformer.h"

namespace {

using namespace semcage;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Bytes per second of a = b + s c over n doubles a array, best of a few runs, on `threads`.
double triad_bandwidth(std::size_t n, unsigned threads) {
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  double best = 1e300;
  for (int run = 0; run < 5; ++run) {
    const auto t0 = Clock::now();
    parallel_for_blocks(
        static_cast<std::ptrdiff_t>(n),
        [&](std::ptrdiff_t s, std::ptrdiff_t e) {
          for (std::ptrdiff_t i = s; i < e; ++i) a[i] = b[i] + 3.0 * c[i];
        },
        threads, 1 << 16);
    best = std::min(best, seconds_since(t0));
    benchmark::DoNotOptimize(a.data());
  }
  return 3.0 * sizeof(double) * static_cast<double>(n) / best;
}

void BM_PerFrameEdit(benchmark::State& state) {
  const Eigen::Index n = state.range(0), c = state.range(1);
  const unsigned threads = static_cast<unsigned>(state.range(2));
  // A selection of 1 in 8 control points; weights in float for the dense baseline.
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Eigen::MatrixXf Wf(n, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < n; ++i) Wf(i, j) = u(rng);
  const Eigen::VectorXf row_sums = Wf.rowwise().sum();
  for (Eigen::Index j = 0; j < c; ++j) Wf.col(j).array() /= row_sums.array();
  const MatrixX3d C = MatrixX3d::Random(c, 3);
  std::vector<int> S;
  for (Eigen::Index j = 0; j < c; j += 8) S.push_back(static_cast<int>(j));
  // The deformer reads only the selected columns: hand it those (in double) and their points.
  Weights Ws(n, static_cast<Eigen::Index>(S.size()));
  MatrixX3d Cs(static_cast<Eigen::Index>(S.size()), 3);
  std::vector<int> local(S.size());
  for (std::size_t k = 0; k < S.size(); ++k) {
    Ws.col(static_cast<Eigen::Index>(k)) = Wf.col(S[k]).cast<double>();
    Cs.row(static_cast<Eigen::Index>(k)) = C.row(S[k]);
    local[k] = static_cast<int>(k);
  }
  const Eigen::MatrixX3f Cf = C.cast<float>();
  const MatrixX3d V = (Wf * Cf).cast<double>();
  SelectionDeformer d;
  d.prepare(Ws, Cs, local, V, threads);
  Ws.resize(0, 0);

  MatrixX3d out(n, 3);
  const Eigen::Matrix3d M = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  double k = 0.0;
  for (auto _ : state) {
    d.deform(M, Eigen::Vector3d(k, 0.0, 0.0), out, threads);
    benchmark::DoNotOptimize(out.data());
    k += 1e-3;
  }

  // Baselines, measured now, on the same threads.
  const double bandwidth = triad_bandwidth(std::size_t{1} << 25, threads);  // 3 x 256 MB
  Eigen::MatrixX3f Vf(n, 3);
  auto t0 = Clock::now();
  parallel_for_blocks(
      n, [&](std::ptrdiff_t b, std::ptrdiff_t e) { Vf.middleRows(b, e - b).noalias() = Wf.middleRows(b, e - b) * Cf; },
      threads, 4096);
  const double dense = seconds_since(t0);
  benchmark::DoNotOptimize(Vf.data());
  t0 = Clock::now();
  const int reps = 20;
  for (int r = 0; r < reps; ++r) d.deform(M, Eigen::Vector3d(1e-3 * r, 0, 0), out, threads);
  const double fast = seconds_since(t0) / reps;

  const double floor = static_cast<double>(d.bytes_per_deform()) / bandwidth;
  state.counters["ms_frame"] = 1e3 * fast;
  state.counters["floor_ms"] = 1e3 * floor;
  state.counters["x_floor"] = fast / floor;
  state.counters["dense_ms"] = 1e3 * dense;
  state.counters["x_dense"] = dense / fast;
  state.counters["GBps"] = bandwidth / 1e9;
}

void BM_GreenPreview(benchmark::State& state) {
  const int points = static_cast<int>(state.range(0)), cage_vertices = static_cast<int>(state.range(1));
  const int selected = static_cast<int>(state.range(2));
  const bench::GeneratedCase g = bench::generated_case(points, cage_vertices);
  const GreenCoordinates gc = green_coordinates(g.mesh.V, g.cage);
  EditSession s(g.mesh, g.cage, WeightMatrix(Weights(gc.phi)), PartHierarchy{});
  s.set_face_weights(gc.psi);
  for (int j = 0; j < selected; ++j) s.apply(parse_command("select point " + std::to_string(j)));
  std::vector<Command> frames;
  for (int f = 0; f < 16; ++f) frames.push_back(parse_command("translate 0 0 " + std::to_string(0.01 * (f + 1))));
  std::size_t f = 0;
  for (auto _ : state) {
    s.preview(frames[f++ % frames.size()]);
    benchmark::DoNotOptimize(s.deformed_vertices().data());
  }
  const double fast = [&] {
    const auto t0 = Clock::now();
    for (const Command& c : frames) s.preview(c);
    return seconds_since(t0) / static_cast<double>(frames.size());
  }();
  // Baseline, measured now: what every Green preview frame cost before, the full product.
  const MatrixX3d C = s.cage_positions();
  const auto t0 = Clock::now();
  const int reps = 16;
  for (int r = 0; r < reps; ++r) {
    MatrixX3d V = green_deform(gc, g.cage, C);
    benchmark::DoNotOptimize(V.data());
  }
  const double full = seconds_since(t0) / reps;
  const MatrixX3d exact = green_deform(gc, g.cage, C);
  state.counters["ms_frame"] = 1e3 * fast;
  state.counters["full_ms"] = 1e3 * full;
  state.counters["x_full"] = full / fast;
  state.counters["max_err"] = (s.deformed_vertices() - exact).cwiseAbs().maxCoeff();
}

}  // namespace

BENCHMARK(BM_GreenPreview)
    ->ArgNames({"points", "cage", "selected"})
    ->Args({10000, 200, 1})
    ->Args({10000, 200, 20})
    ->Args({10000, 200, 100})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50);

BENCHMARK(BM_PerFrameEdit)
    ->ArgNames({"vertices", "cage", "threads"})
    ->Args({100000, 1000, 1})
    ->Args({100000, 1000, 2})
    ->Args({1000000, 1000, 1})
    ->Args({1000000, 1000, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

BENCHMARK_MAIN();
