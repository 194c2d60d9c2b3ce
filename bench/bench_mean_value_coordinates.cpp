// Benchmarks for mean value coordinates and what the editor does with them every frame.
//
//   ./build/bench/semcage_bench                                      (about two minutes)
//   ./build/bench/semcage_bench --benchmark_filter=BM_WeightsLarge   (1M points: 1.5 min, 8 GB)
// Figures and how to read them: docs/performance.md.
//
// Weights. Every BM_Weights benchmark times, in each iteration and on the same clock (wall time),
// first the baseline -- a plain single-threaded transcription of the pseudo-code of Ju, Schaefer,
// Warren 2005, Figure 4 (below, namespace baseline) -- and then semcage::mean_value_coordinates,
// on the same points and cage, and reports
//   baseline_ms   the baseline's time per iteration
//   fast_ms       semcage's time per iteration (also the benchmark's Time, UseManualTime)
//   speedup       baseline_ms / fast_ms: the figure to quote
//   evals_per_s   #P * #F_cage / fast time (point-triangle evaluations per second)
// Cases:
//   BM_Weights/<model>/...            the bundled critter and the authors' hand, bob and teapot
//                                     (SEMCAGE_SEED_DIR, outside the repository; their
//                                     benchmarks report "seed data not found at ..." otherwise)
//   BM_Weights/points:N/cage:C/...    generated: a bumpy torus of N vertices inside a torus cage
//                                     of C vertices (2C triangles), C = 50, 200, 1000
//   BM_WeightsLarge/points:1000000/cage:1000/...   the same at 1M points, registered only when
//                                     --benchmark_filter mentions BM_WeightsLarge. Its baseline
//                                     runs on every 100th point (10,000 points, ~5 s) and its
//                                     time is scaled by 100 (the baseline's cost is linear in
//                                     the points; the scaled time omits writing an 8 GB matrix,
//                                     so it flatters the baseline).
// each with /kernel:K (automatic = the widest SIMD kernel of this CPU, or avx2, portable,
// reference; see semcage::MvcKernel) and /threads:T. Iteration counts are fixed (the baseline is
// slow); add --benchmark_repetitions=N for spread.
//
// Also, for the hand: BM_Deform_hand, the per-frame product V = W * C (Eigen dense, W #V by #C,
// C #C by 3), and BM_LoadWeights_{scw,coord}_hand, reading its weights back from a .scw and a
// .coord file (written once to a temporary directory, removed at exit).
//
// At startup the baseline and semcage are compared on the first kCheckPoints vertices of every
// model found and of every generated case; the program aborts with a message if any weight
// differs by more than 1e-9 (points the baseline finds on the cage, where both switch to
// interpolation, are skipped and counted).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/core/mesh.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/weights_io.h"
#include "bench_support.h"

namespace {

using semcage::MatrixX3d;
using semcage::Mesh;
using semcage::Weights;

// ------------------------------------------------------------------------------------------------
// The baseline: Ju et al. 2005, Figure 4, transcribed for coordinates (w_j accumulated per cage
// vertex instead of f(x) = sum w_j f_j / sum w_j). Angles by asin, s_i by sqrt(1 - c_i^2), one
// thread, no precomputation across points. The only additions to the pseudo-code are two clamps
// that keep asin and sqrt in their domain (|l_i/2| <= 1, 1 - c_i^2 >= 0) under rounding.
namespace baseline {

struct Result {
  Weights W;
  std::vector<bool> on_cage;  ///< point handled by the on-vertex or on-triangle case
};

Result mean_value_coordinates(const MatrixX3d& P, const Mesh& cage) {
  const Eigen::Index np = P.rows(), nc = cage.V.rows(), nf = cage.F.rows();
  const double eps = 1e-10;                                          // the paper's epsilon
  const double snap = eps * semcage::bounding_box_diagonal(cage.V);  // "d_j < eps", scaled
  Result r{Weights::Zero(np, nc), std::vector<bool>(static_cast<std::size_t>(np), false)};
  std::vector<Eigen::Vector3d> u(static_cast<std::size_t>(nc));
  std::vector<double> d(static_cast<std::size_t>(nc));
  for (Eigen::Index i = 0; i < np; ++i) {
    const Eigen::Vector3d x = P.row(i).transpose();
    // for each vertex p_j: d_j = |p_j - x|; if d_j < eps return f_j; u_j = (p_j - x) / d_j
    bool done = false;
    for (Eigen::Index j = 0; j < nc && !done; ++j) {
      const Eigen::Vector3d v = cage.V.row(j).transpose() - x;
      d[j] = v.norm();
      if (d[j] < snap) {
        r.W.row(i).setZero();
        r.W(i, j) = 1.0;
        r.on_cage[i] = done = true;
      }
      u[j] = v / d[j];
    }
    if (done) continue;
    double total_w = 0.0;
    for (Eigen::Index f = 0; f < nf && !done; ++f) {
      const int p[3] = {cage.F(f, 0), cage.F(f, 1), cage.F(f, 2)};
      double theta[3], l[3];
      for (int k = 0; k < 3; ++k) {
        // l_i = |u_{i+1} - u_{i-1}|, theta_i = 2 arcsin(l_i / 2)
        l[k] = (u[p[(k + 1) % 3]] - u[p[(k + 2) % 3]]).norm();
        theta[k] = 2.0 * std::asin(std::min(1.0, l[k] / 2.0));
      }
      const double h = (theta[0] + theta[1] + theta[2]) / 2.0;
      if (std::numbers::pi - h < eps) {
        // x lies on t: use 2D barycentric coordinates, w_i = sin(theta_i) d_{i-1} d_{i+1}
        r.W.row(i).setZero();
        double sum = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double wk = std::sin(theta[k]) * d[p[(k + 2) % 3]] * d[p[(k + 1) % 3]];
          r.W(i, p[k]) += wk;
          sum += wk;
        }
        r.W.row(i) /= sum;
        r.on_cage[i] = done = true;
        break;
      }
      // c_i = 2 sin(h) sin(h - theta_i) / (sin(theta_{i+1}) sin(theta_{i-1})) - 1
      // s_i = sign(det[u_1, u_2, u_3]) sqrt(1 - c_i^2)
      const double det = u[p[0]].dot(u[p[1]].cross(u[p[2]]));
      const double sign = det < 0.0 ? -1.0 : 1.0;
      double c[3], s[3];
      bool skip = false;
      for (int k = 0; k < 3; ++k) {
        c[k] =
            2.0 * std::sin(h) * std::sin(h - theta[k]) / (std::sin(theta[(k + 1) % 3]) * std::sin(theta[(k + 2) % 3])) -
            1.0;
        s[k] = sign * std::sqrt(std::max(0.0, 1.0 - c[k] * c[k]));
        if (std::abs(s[k]) <= eps) skip = true;  // x on t's plane, outside t: ignore t
      }
      if (skip) continue;
      // w_i = (theta_i - c_{i+1} theta_{i-1} - c_{i-1} theta_{i+1}) / (d_i sin(theta_{i+1}) s_{i-1})
      for (int k = 0; k < 3; ++k) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        const double wk = (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) / (d[p[k]] * std::sin(theta[k1]) * s[k2]);
        r.W(i, p[k]) += wk;
        total_w += wk;
      }
    }
    if (!done) r.W.row(i) /= total_w;
  }
  return r;
}

}  // namespace baseline

// ------------------------------------------------------------------------------------------------
// Models, loaded once on first use.

struct Model {
  std::string name;
  Mesh mesh, cage;
  bool ok = false;
  std::string error;
};

// Generated cases: see bench_support.h.
Model generated(int points, int cage_vertices) {
  semcage::bench::GeneratedCase g = semcage::bench::generated_case(points, cage_vertices);
  Model m;
  m.name = std::move(g.name);
  m.cage = std::move(g.cage);
  m.mesh = std::move(g.mesh);
  m.ok = true;
  return m;
}

const Model& model(const std::string& name) {
  static std::map<std::string, Model> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  Model& m = cache[name];
  m.name = name;
  if (name.starts_with("points:")) {
    int points = 0, cage = 0;
    std::sscanf(name.c_str(), "points:%d/cage:%d", &points, &cage);
    m = generated(points, cage);
    return m;
  }
  std::string mesh_path, cage_path;
  if (!semcage::bench::model_paths(name, SEMCAGE_SAMPLE_DIR, SEMCAGE_SEED_DIR, mesh_path, cage_path, m.error)) return m;
  try {
    m.mesh = semcage::io::read_mesh(mesh_path);
    m.cage = semcage::io::read_mesh(cage_path);
    m.ok = true;
  } catch (const std::exception& e) {
    m.error = e.what();
  }
  return m;
}

double evaluations(const Model& m) {
  return static_cast<double>(m.mesh.num_vertices()) * static_cast<double>(m.cage.num_faces());
}

// ------------------------------------------------------------------------------------------------
// The one-time agreement check.

constexpr Eigen::Index kCheckPoints = 300;

void check_agreement(const Model& m) {
  const Eigen::Index n = std::min(kCheckPoints, m.mesh.num_vertices());
  const MatrixX3d P = m.mesh.V.topRows(n);
  semcage::MvcOptions options;
  options.threads = 1;
  const Weights ours = semcage::mean_value_coordinates(P, m.cage, options);
  const baseline::Result base = baseline::mean_value_coordinates(P, m.cage);
  double worst = 0.0;
  Eigen::Index worst_i = 0, worst_j = 0, skipped = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (base.on_cage[i]) {
      ++skipped;
      continue;
    }
    for (Eigen::Index j = 0; j < ours.cols(); ++j) {
      const double diff = std::abs(ours(i, j) - base.W(i, j));
      if (!(diff <= worst)) {  // also catches NaN
        worst = std::isnan(diff) ? INFINITY : diff;
        worst_i = i, worst_j = j;
      }
    }
  }
  std::fprintf(stderr, "MVC check %-24s max |baseline - semcage| = %.3g over %lld points (%lld on the cage, skipped)\n",
               m.name.c_str(), worst, static_cast<long long>(n - skipped), static_cast<long long>(skipped));
  if (!(worst <= 1e-9)) {
    std::fprintf(stderr,
                 "semcage_bench: the baseline and semcage::mean_value_coordinates disagree on %s: "
                 "point %lld, cage vertex %lld: baseline %.17g, semcage %.17g\n",
                 m.name.c_str(), static_cast<long long>(worst_i), static_cast<long long>(worst_j),
                 base.W(worst_i, worst_j), ours(worst_i, worst_j));
    std::abort();
  }
}

// ------------------------------------------------------------------------------------------------
// Coordinates: the baseline and semcage side by side.

struct WeightsCase {
  std::string model;
  semcage::MvcKernel kernel;
  unsigned threads;
  Eigen::Index baseline_stride;  ///< the baseline runs on every k-th point, its time scaled by k
};

void BM_Weights(benchmark::State& state, const WeightsCase& c) {
  const Model& m = model(c.model);
  if (!m.ok) {
    state.SkipWithError(m.error.c_str());
    return;
  }
  const Eigen::Index np = m.mesh.num_vertices();
  const MatrixX3d baseline_points =
      c.baseline_stride > 1 ? semcage::bench::every_kth(m.mesh.V, c.baseline_stride) : MatrixX3d();
  const MatrixX3d& base_P = c.baseline_stride > 1 ? baseline_points : m.mesh.V;
  const double base_scale = static_cast<double>(np) / static_cast<double>(base_P.rows());
  semcage::MvcOptions options;
  options.threads = c.threads;
  options.kernel = c.kernel;
  semcage::bench::run_side_by_side(
      state, base_scale, evaluations(m),
      [&] {
        baseline::Result r = baseline::mean_value_coordinates(base_P, m.cage);
        benchmark::DoNotOptimize(r.W.data());
      },
      [&] {
        Weights W = semcage::mean_value_coordinates(m.mesh.V, m.cage, options);
        benchmark::DoNotOptimize(W.data());
      });
  state.SetLabel(
      semcage::mvc_kernel_name(c.kernel == semcage::MvcKernel::automatic ? semcage::mvc_best_kernel() : c.kernel));
}

void register_weights(const std::string& family, const std::string& model_name, int iterations,
                      Eigen::Index baseline_stride, bool all_kernels) {
  semcage::bench::register_kernels(
      family, model_name, iterations, baseline_stride, all_kernels, BM_Weights,
      semcage::bench::KernelApi<semcage::MvcKernel>{semcage::mvc_kernel_available, semcage::mvc_best_kernel,
                                                    semcage::mvc_kernel_name});
}

void register_weights_benchmarks(bool large) {
  for (const char* name : {"critter", "hand", "bob", "teapot"}) register_weights("BM_Weights", name, 1, 1, false);
  register_weights("BM_Weights", "points:10000/cage:50", 5, 1, true);
  register_weights("BM_Weights", "points:10000/cage:200", 3, 1, true);
  register_weights("BM_Weights", "points:10000/cage:1000", 1, 1, true);
  if (large) register_weights("BM_WeightsLarge", "points:1000000/cage:1000", 1, 100, false);
}

// ------------------------------------------------------------------------------------------------
// The hand's weights, for the per-frame product and the weights files.

struct HandWeights {
  bool ok = false;
  std::string error;
  semcage::io::WeightsData data;
  std::filesystem::path dir, scw, coord;
};

HandWeights& hand_weights() {
  static HandWeights hw = [] {
    HandWeights h;
    const Model& m = model("hand");
    if (!m.ok) {
      h.error = m.error;
      return h;
    }
    h.data.coordinate_name = "Mean Value Coordinates";
    h.data.W = semcage::mean_value_coordinates(m.mesh.V, m.cage);
    return h;
  }();
  return hw;
}

// Writes the .scw and .coord files once; they are removed by remove_weight_files() at exit.
HandWeights& hand_weight_files() {
  HandWeights& h = hand_weights();
  if (!h.error.empty() || h.ok) return h;
  try {
    const Model& m = model("hand");
    h.dir = std::filesystem::temp_directory_path() / ("semcage_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(h.dir);
    h.scw = h.dir / "hand.scw";
    h.coord = h.dir / "hand.coord";
    semcage::io::save_weights(h.scw.string(), h.data, m.mesh, m.cage);
    semcage::io::save_weights(h.coord.string(), h.data, m.mesh, m.cage);
    h.ok = true;
  } catch (const std::exception& e) {
    h.error = std::string("cannot write the weights files: ") + e.what();
  }
  return h;
}

void remove_weight_files() {
  static bool removed = false;
  if (removed) return;
  removed = true;
  HandWeights& h = hand_weights();
  if (h.dir.empty()) return;
  std::error_code ec;
  std::filesystem::remove_all(h.dir, ec);
}

void BM_Deform_hand(benchmark::State& state) {
  const Model& m = model("hand");
  const HandWeights& h = hand_weights();
  if (!m.ok) {
    state.SkipWithError(h.error.c_str());
    return;
  }
  const Weights& W = h.data.W.as_double();
  // A deformed cage: the rest cage, slightly moved, so the product is not trivially the rest mesh.
  MatrixX3d C = m.cage.V;
  C.col(1).array() += 0.01 * C.col(0).array();
  MatrixX3d V(W.rows(), 3);
  for (auto _ : state) {
    V.noalias() = W * C;
    benchmark::DoNotOptimize(V.data());
    benchmark::ClobberMemory();
  }
  state.counters["verts_per_s"] =
      benchmark::Counter(static_cast<double>(W.rows()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Deform_hand)->Unit(benchmark::kMicrosecond);

void load_weights_benchmark(benchmark::State& state, bool binary) {
  const Model& m = model("hand");
  HandWeights& h = hand_weight_files();
  if (!h.ok) {
    state.SkipWithError(h.error.c_str());
    return;
  }
  const std::filesystem::path& path = binary ? h.scw : h.coord;
  for (auto _ : state) {
    semcage::io::WeightsData w = semcage::io::load_weights(path.string(), m.mesh, m.cage);
    benchmark::DoNotOptimize(w.W.as_double().data());
  }
  const auto bytes = static_cast<std::size_t>(std::filesystem::file_size(path));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
  if (!binary) return;
  // Against reading the same bytes into fresh memory, as any loader must (the file is in the page
  // cache after the first run, so "disk speed" is the copy from it): the loader (map, check
  // sizes and hashes, one copy into the matrix) next to the bare cost of the bytes.
  double read_s = 1e300, load_s = 1e300;
  for (int run = 0; run < 10; ++run) {
    auto t0 = std::chrono::steady_clock::now();
    std::unique_ptr<char[]> buffer(new char[bytes]);
    std::FILE* f = std::fopen(path.string().c_str(), "rb");
    const std::size_t got = f ? std::fread(buffer.get(), 1, bytes, f) : 0;
    if (f) std::fclose(f);
    benchmark::DoNotOptimize(buffer.get());
    buffer.reset();
    read_s = std::min(read_s, semcage::bench::seconds_since(t0));
    if (got != bytes) state.SkipWithError("could not read the .scw back");
    t0 = std::chrono::steady_clock::now();
    semcage::io::WeightsData w = semcage::io::load_weights(path.string(), m.mesh, m.cage);
    benchmark::DoNotOptimize(w.W.as_double().data());
    load_s = std::min(load_s, semcage::bench::seconds_since(t0));
  }
  state.counters["read_ms"] = 1e3 * read_s;
  state.counters["load_ms"] = 1e3 * load_s;
  state.counters["x_read"] = load_s / read_s;
}

void BM_LoadWeights_scw_hand(benchmark::State& state) { load_weights_benchmark(state, true); }
void BM_LoadWeights_coord_hand(benchmark::State& state) { load_weights_benchmark(state, false); }
BENCHMARK(BM_LoadWeights_scw_hand)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadWeights_coord_hand)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  bool large = false;
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--benchmark_filter=", 19) == 0 && std::strstr(argv[i], "BM_WeightsLarge")) large = true;
  register_weights_benchmarks(large);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::vector<std::string> checked = {
      "critter", "hand", "bob", "teapot", "points:10000/cage:50", "points:10000/cage:200", "points:10000/cage:1000"};
  if (large) checked.push_back("points:1000000/cage:1000");
  for (const std::string& name : checked) {
    const Model& m = model(name);
    if (m.ok)
      check_agreement(m);
    else
      std::fprintf(stderr, "MVC check %-8s skipped: %s\n", name.c_str(), m.error.c_str());
  }
  std::fprintf(stderr, "MVC kernel: %s\n", semcage::mvc_kernel_name(semcage::mvc_best_kernel()));
  std::atexit(remove_weight_files);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  remove_weight_files();
  return 0;
}
