// Benchmarks for mean value coordinates and what the editor does with them every frame.
//
//   ./build/bench/semcage_bench --benchmark_min_time=0.2
//
// Models: the bundled sample (data/sample/critter.off in its critter_cage.off, always present)
// and the authors' seed models hand, bob and teapot (SEMCAGE_SEED_DIR, outside the repository;
// their benchmarks report "seed data not found at ..." when it is missing).
//
// For each model:
//   BM_Baseline/<model>            a plain single-threaded transcription of the pseudo-code of
//                                  Ju, Schaefer, Warren 2005, Figure 4 (below, namespace baseline)
//   BM_Semcage/<model>/threads:N   semcage::mean_value_coordinates with MvcOptions::threads = N
// Both compute the full #V by #C weight matrix of every mesh vertex, at full size (no subset):
// the largest case, the teapot, is 11647 points x 400 cage triangles = 4.7M point-triangle
// evaluations, well under a second per iteration, so the whole run stays short (an iteration
// longer than --benchmark_min_time simply runs once). Every one of them reports
//   evals_per_s = #V * #F_cage / time   (point-triangle evaluations per second)
// on the same clock (real time, UseRealTime everywhere), so semcage / baseline is the ratio of
// their evals_per_s.
//
// Also, for the hand: BM_Deform_hand, the per-frame product V = W * C (Eigen dense, W #V by #C,
// C #C by 3), and BM_LoadWeights_{scw,coord}_hand, reading its weights back from a .scw and a
// .coord file (written once to a temporary directory, removed at exit).
//
// At startup the baseline and semcage are compared on the first kCheckPoints vertices of every
// model found; the program aborts with a message if any weight differs by more than 1e-9 (points
// the baseline finds on the cage, where both switch to interpolation, are skipped and counted).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

#include "core/mean_value_coordinates.h"
#include "core/mesh.h"
#include "io/mesh_io.h"
#include "io/weights_io.h"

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
  const double eps = 1e-10;                                           // the paper's epsilon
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
        c[k] = 2.0 * std::sin(h) * std::sin(h - theta[k]) /
                   (std::sin(theta[(k + 1) % 3]) * std::sin(theta[(k + 2) % 3])) -
               1.0;
        s[k] = sign * std::sqrt(std::max(0.0, 1.0 - c[k] * c[k]));
        if (std::abs(s[k]) <= eps) skip = true;  // x on t's plane, outside t: ignore t
      }
      if (skip) continue;
      // w_i = (theta_i - c_{i+1} theta_{i-1} - c_{i-1} theta_{i+1}) / (d_i sin(theta_{i+1}) s_{i-1})
      for (int k = 0; k < 3; ++k) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        const double wk = (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) /
                          (d[p[k]] * std::sin(theta[k1]) * s[k2]);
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

const Model& model(const std::string& name) {
  static std::map<std::string, Model> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  Model& m = cache[name];
  m.name = name;
  const bool sample = name == "critter";
  const std::filesystem::path dir = sample ? SEMCAGE_SAMPLE_DIR : SEMCAGE_SEED_DIR;
  const std::string ext = sample ? ".off" : ".obj";
  const std::filesystem::path mesh_path = dir / (name + ext), cage_path = dir / (name + "_cage" + ext);
  std::error_code ec;
  if (!std::filesystem::exists(mesh_path, ec) || !std::filesystem::exists(cage_path, ec)) {
    m.error = std::string(sample ? "sample data" : "seed data") + " not found at " + dir.string() +
              " (" + mesh_path.filename().string() + ", " + cage_path.filename().string() + ")";
    return m;
  }
  try {
    m.mesh = semcage::io::read_mesh(mesh_path.string());
    m.cage = semcage::io::read_mesh(cage_path.string());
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
  std::fprintf(stderr, "MVC check %-8s max |baseline - semcage| = %.3g over %lld points (%lld on the cage, skipped)\n",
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
// Coordinates.

void BM_Baseline(benchmark::State& state, const char* name) {
  const Model& m = model(name);
  if (!m.ok) {
    state.SkipWithError(m.error.c_str());
    return;
  }
  for (auto _ : state) {
    baseline::Result r = baseline::mean_value_coordinates(m.mesh.V, m.cage);
    benchmark::DoNotOptimize(r.W.data());
    benchmark::ClobberMemory();
  }
  state.counters["evals_per_s"] = benchmark::Counter(evaluations(m), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Semcage(benchmark::State& state, const char* name) {
  const Model& m = model(name);
  if (!m.ok) {
    state.SkipWithError(m.error.c_str());
    return;
  }
  semcage::MvcOptions options;
  options.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    Weights W = semcage::mean_value_coordinates(m.mesh.V, m.cage, options);
    benchmark::DoNotOptimize(W.data());
    benchmark::ClobberMemory();
  }
  state.counters["evals_per_s"] = benchmark::Counter(evaluations(m), benchmark::Counter::kIsIterationInvariantRate);
}

#define SEMCAGE_MVC_BENCHMARKS(model_name)                                                      \
  BENCHMARK_CAPTURE(BM_Baseline, model_name, #model_name)                                      \
      ->Unit(benchmark::kMillisecond)                                                          \
      ->UseRealTime();                                                                         \
  BENCHMARK_CAPTURE(BM_Semcage, model_name, #model_name)                                       \
      ->ArgName("threads")                                                                     \
      ->Arg(1)                                                                                 \
      ->Arg(2)                                                                                 \
      ->Unit(benchmark::kMillisecond)                                                          \
      ->UseRealTime()

SEMCAGE_MVC_BENCHMARKS(critter);
SEMCAGE_MVC_BENCHMARKS(hand);
SEMCAGE_MVC_BENCHMARKS(bob);
SEMCAGE_MVC_BENCHMARKS(teapot);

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
  const Weights& W = h.data.W;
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
    benchmark::DoNotOptimize(w.W.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(std::filesystem::file_size(path)));
}

void BM_LoadWeights_scw_hand(benchmark::State& state) { load_weights_benchmark(state, true); }
void BM_LoadWeights_coord_hand(benchmark::State& state) { load_weights_benchmark(state, false); }
BENCHMARK(BM_LoadWeights_scw_hand)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadWeights_coord_hand)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const char* name : {"critter", "hand", "bob", "teapot"}) {
    const Model& m = model(name);
    if (m.ok) check_agreement(m);
    else std::fprintf(stderr, "MVC check %-8s skipped: %s\n", name, m.error.c_str());
  }
  std::atexit(remove_weight_files);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  remove_weight_files();
  return 0;
}
