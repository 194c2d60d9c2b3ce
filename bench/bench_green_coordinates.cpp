// Benchmarks for Green coordinates (Lipman, Levin, Cohen-Or 2008).
//
//   ./build/bench/semcage_green_bench                                       (a few minutes)
//   ./build/bench/semcage_green_bench --benchmark_filter=BM_GreenLarge       (1M points, 4.8 GB)
// Figures and how to read them: docs/performance.md.
//
// Every BM_Green benchmark times, in each iteration and on the same clock (wall time), first the
// baseline -- a plain single-threaded transcription of the paper's Algorithm 1 (GCTriInt and the
// 3x3 solve through the normals N_l; below, namespace baseline) -- and then
// semcage::green_coordinates, on the same points and cage, and reports
//   baseline_ms   the baseline's time per iteration
//   fast_ms       semcage's time per iteration (also the benchmark's Time, UseManualTime)
//   speedup       baseline_ms / fast_ms: the figure to quote
//   evals_per_s   #P * #F_cage / fast time (point-triangle evaluations per second)
// Cases (Green coordinates are computed inside the cage only, so every case's points are inside):
//   BM_Green/<model>/...            the bundled critter and the authors' hand, bob and teapot
//                                   (SEMCAGE_SEED_DIR, outside the repository; their benchmarks
//                                   report "seed data not found at ..." otherwise), each with the
//                                   mesh vertices whose winding number is at least 0.5 (the few
//                                   outside are left out, as Green coordinates do not reproduce them)
//   BM_Green/points:N/cage:C/...    generated: a bumpy torus of N vertices inside a torus cage of
//                                   C vertices (2C triangles), C = 50, 200, 1000
//   BM_GreenLarge/points:1000000/cage:C/...  the same at 1M points, C = 50 and 200 (1.2 and
//                                   4.8 GB of phi and psi), registered only when
//                                   --benchmark_filter mentions BM_GreenLarge. Its baseline runs
//                                   on every 100th point and its time is scaled by 100 (the
//                                   baseline's cost is linear in the points; the scaled time
//                                   omits writing most of the result, which flatters the
//                                   baseline). 1M x 1000 would need 24 GB for phi and psi, more
//                                   than the benchmark machine has.
// each with /kernel:K (automatic = the widest SIMD kernel of this CPU, or avx2, portable,
// reference; see semcage::GreenKernel) and /threads:T. Iteration counts are fixed (the baseline
// is slow); add --benchmark_repetitions=N for spread.
//
// At startup semcage is compared on kCheckPoints points of every case found with the same
// baseline evaluated in long double (64-bit significand); the program aborts with a message if
// any phi or psi differs by more than 1e-9 of its row's largest entry. It also prints how far
// the double baseline itself is from that, and from semcage: near a cage face the baseline
// loses digits (its 3x3 solve divides by a triple product that vanishes with the height over the
// face), e.g. 1.4e-9 on a vertex of the hand 2.4e-4 of the cage diagonal from a face's plane,
// where semcage is within 1.2e-12. Points where the baseline drops a face (|w| below its
// epsilon) are skipped and counted; none are expected inside.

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
#include <numbers>
#include <string>
#include <system_error>
#include <vector>

#include "semcage/core/cage_check.h"
#include "semcage/core/green_coordinates.h"
#include "semcage/core/mesh.h"
#include "semcage/io/mesh_io.h"
#include "bench_support.h"

namespace {

using semcage::GreenCoordinates;
using semcage::MatrixX3d;
using semcage::Mesh;

// ------------------------------------------------------------------------------------------------
// The baseline: Lipman et al. 2008, Algorithm 1, as printed: for each point and each cage
// triangle, six calls of GCTriInt (three over the sub-triangles around the foot p of the point on
// the triangle's plane, three over the faces of the cone from the point), the normals N_l of the
// cone's faces, and φ from (N_{l+1}·w) / (N_{l+1}·v_l). One thread, nothing precomputed across
// points or triangles. The only additions to the pseudo-code: acos arguments clamped to [-1, 1]
// under rounding, and a zero-area sub-triangle (λ = 0 or a zero-length side, where the formula is
// 0 · log 0) counted as 0.
namespace baseline {

template <class T>
T sign(T x) {
  return x > T(0) ? T(1) : (x < T(0) ? T(-1) : T(0));
}

// GCTriInt(p, v1, v2, η) of the paper.
template <class T>
T gc_tri_int(const Eigen::Matrix<T, 3, 1>& p, const Eigen::Matrix<T, 3, 1>& v1, const Eigen::Matrix<T, 3, 1>& v2,
             const Eigen::Matrix<T, 3, 1>& eta) {
  using std::abs, std::acos, std::atan, std::cos, std::log, std::sin, std::sqrt;
  const T pi = std::numbers::pi_v<T>;
  const T l21 = (v2 - v1).norm(), lp1 = (p - v1).norm(), l1p = (v1 - p).norm(), l2p = (v2 - p).norm();
  if (l21 == T(0) || lp1 == T(0) || l2p == T(0)) return T(0);
  const T alpha = acos(std::clamp<T>((v2 - v1).dot(p - v1) / (l21 * lp1), T(-1), T(1)));
  const T beta = acos(std::clamp<T>((v1 - p).dot(v2 - p) / (l1p * l2p), T(-1), T(1)));
  const T lambda = (p - v1).squaredNorm() * sin(alpha) * sin(alpha);
  if (!(lambda > T(0))) return T(0);
  const T c = (p - eta).squaredNorm();
  T I[2];
  const T thetas[2] = {pi - alpha, pi - alpha - beta};
  for (int k = 0; k < 2; ++k) {
    const T S = sin(thetas[k]), C = cos(thetas[k]);
    I[k] = T(-0.5) * sign(S) *
           (T(2) * sqrt(c) * atan(sqrt(c) * C / sqrt(lambda + S * S * c)) +
            sqrt(lambda) *
                log(T(2) * sqrt(lambda) * S * S / ((T(1) - C) * (T(1) - C)) *
                    (T(1) - T(2) * c * C / (c * (T(1) + C) + lambda + sqrt(lambda * lambda + lambda * c * S * S)))));
  }
  return T(-1) / (T(4) * pi) * abs(I[0] - I[1] - sqrt(c) * beta);
}

template <class T>
struct Result {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix phi, psi;            ///< #P by #C, #P by #F
  std::vector<bool> dropped;  ///< a face's φ term skipped (|w| <= ε)
};

// Algorithm 1 in arithmetic T: double for the benchmark, long double for the start-up check.
template <class T>
Result<T> green_coordinates(const MatrixX3d& P, const Mesh& cage, double epsilon) {
  using V3 = Eigen::Matrix<T, 3, 1>;
  using std::abs;
  const Eigen::Index np = P.rows(), nc = cage.V.rows(), nf = cage.F.rows();
  Result<T> r;
  r.phi.setZero(np, nc);
  r.psi.setZero(np, nf);
  r.dropped.assign(static_cast<std::size_t>(np), false);
  const V3 origin = V3::Zero();
  for (Eigen::Index i = 0; i < np; ++i) {
    const V3 eta = P.row(i).transpose().template cast<T>();
    for (Eigen::Index j = 0; j < nf; ++j) {
      V3 v[3];
      for (int l = 0; l < 3; ++l) v[l] = cage.V.row(cage.F(j, l)).transpose().template cast<T>() - eta;
      const V3 n = (v[1] - v[0]).cross(v[2] - v[0]).normalized();  // n(t_j)
      const V3 p = v[0].dot(n) * n;
      T s[3], I[3], II[3];
      V3 N[3];
      for (int l = 0; l < 3; ++l) {
        const V3& a = v[l];
        const V3& b = v[(l + 1) % 3];
        s[l] = sign<T>((a - p).cross(b - p).dot(n));
        I[l] = gc_tri_int<T>(p, a, b, origin);
        II[l] = gc_tri_int<T>(origin, b, a, origin);
        const V3 q = b.cross(a);
        N[l] = q / q.norm();
      }
      const T face = -abs(s[0] * I[0] + s[1] * I[1] + s[2] * I[2]);
      r.psi(i, j) = -face;
      const V3 w = n * face + N[0] * II[0] + N[1] * II[1] + N[2] * II[2];
      if (w.norm() > T(epsilon)) {
        for (int l = 0; l < 3; ++l) {
          const V3& Nl = N[(l + 1) % 3];
          r.phi(i, cage.F(j, l)) += Nl.dot(w) / Nl.dot(v[l]);
        }
      } else {
        r.dropped[static_cast<std::size_t>(i)] = true;
      }
    }
  }
  return r;
}

}  // namespace baseline

// ------------------------------------------------------------------------------------------------
// Cases, built or loaded once on first use.

struct Model {
  std::string name;
  MatrixX3d points;  ///< inside the cage
  Mesh cage;
  Eigen::Index all_points = 0;
  bool ok = false;
  std::string error;
};

// Generated cases (bench_support.h): the points are the vertices of the bumpy torus inside the
// cage. Checked to lie inside (winding number) at start-up.
Model generated(int points, int cage_vertices) {
  semcage::bench::GeneratedCase g = semcage::bench::generated_case(points, cage_vertices);
  Model m;
  m.name = std::move(g.name);
  m.cage = std::move(g.cage);
  m.points = std::move(g.mesh.V);
  m.all_points = m.points.rows();
  m.ok = true;
  return m;
}

MatrixX3d inside_rows(const MatrixX3d& V, const Eigen::VectorXd& winding) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (winding(i) >= 0.5) keep.push_back(i);
  MatrixX3d P(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = V.row(keep[i]);
  return P;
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
    const Eigen::VectorXd w = semcage::winding_numbers(m.points, m.cage);
    if (!(w.minCoeff() > 0.99)) {
      std::fprintf(stderr, "semcage_green_bench: %s: a generated point is outside its cage (winding %g)\n",
                   name.c_str(), w.minCoeff());
      std::abort();
    }
    return m;
  }
  std::string mesh_path, cage_path;
  if (!semcage::bench::model_paths(name, SEMCAGE_SAMPLE_DIR, SEMCAGE_SEED_DIR, mesh_path, cage_path, m.error)) return m;
  try {
    const Mesh mesh = semcage::io::read_mesh(mesh_path);
    m.cage = semcage::io::read_mesh(cage_path);
    m.points = inside_rows(mesh.V, semcage::winding_numbers(mesh.V, m.cage));
    m.all_points = mesh.V.rows();
    m.ok = true;
  } catch (const std::exception& e) {
    m.error = e.what();
  }
  return m;
}

double evaluations(const Model& m) {
  return static_cast<double>(m.points.rows()) * static_cast<double>(m.cage.num_faces());
}

double baseline_epsilon(const Mesh& cage) { return 1e-12 * semcage::bounding_box_diagonal(cage.V); }

// ------------------------------------------------------------------------------------------------
// The one-time agreement check: kCheckPoints points spread over the case.

constexpr Eigen::Index kCheckPoints = 300;

// max over rows i and columns j of |a_ij - b_ij| / max_j |b_ij|.
double row_relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::vector<bool>& skip,
                    Eigen::Index* where) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    if (skip[static_cast<std::size_t>(i)]) continue;
    const double scale = b.row(i).cwiseAbs().maxCoeff();
    const double d = (a.row(i) - b.row(i)).cwiseAbs().maxCoeff() / scale;
    if (!(d <= worst)) {  // also catches NaN
      worst = std::isnan(d) ? INFINITY : d;
      *where = i;
    }
  }
  return worst;
}

void check_agreement(const Model& m) {
  const Eigen::Index n = std::min(kCheckPoints, m.points.rows());
  const Eigen::Index stride = std::max<Eigen::Index>(1, m.points.rows() / n);
  MatrixX3d P(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) P.row(i) = m.points.row(i * stride);
  semcage::GreenOptions options;
  options.threads = 1;
  const GreenCoordinates ours = semcage::green_coordinates(P, m.cage, options);
  const double epsilon = baseline_epsilon(m.cage);
  const baseline::Result<double> base = baseline::green_coordinates<double>(P, m.cage, epsilon);
  const baseline::Result<long double> wide = baseline::green_coordinates<long double>(P, m.cage, epsilon);
  const Eigen::MatrixXd wide_phi = wide.phi.cast<double>(), wide_psi = wide.psi.cast<double>();
  std::vector<bool> skip(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < skip.size(); ++i) skip[i] = base.dropped[i] || wide.dropped[i];
  const Eigen::Index skipped = std::count(skip.begin(), skip.end(), true);
  Eigen::Index phi_i = 0, psi_i = 0, k = 0;
  const double phi = row_relative(ours.phi, wide_phi, skip, &phi_i);
  const double psi = row_relative(ours.psi, wide_psi, skip, &psi_i);
  std::fprintf(stderr,
               "Green check %-24s %lld points (%lld skipped), max |x - baseline in long double| / row max: "
               "semcage phi %.2g psi %.2g; baseline phi %.2g psi %.2g; |semcage - baseline| phi %.2g psi %.2g\n",
               m.name.c_str(), static_cast<long long>(n - skipped), static_cast<long long>(skipped), phi, psi,
               row_relative(base.phi, wide_phi, skip, &k), row_relative(base.psi, wide_psi, skip, &k),
               row_relative(ours.phi, base.phi, skip, &k), row_relative(ours.psi, base.psi, skip, &k));
  if (!(phi <= 1e-9) || !(psi <= 1e-9)) {
    std::fprintf(stderr,
                 "semcage_green_bench: the baseline (in long double) and semcage::green_coordinates disagree on %s "
                 "(phi: point %lld, psi: point %lld)\n",
                 m.name.c_str(), static_cast<long long>(phi_i), static_cast<long long>(psi_i));
    std::abort();
  }
}

// ------------------------------------------------------------------------------------------------
// The baseline and semcage side by side.

struct GreenCase {
  std::string model;
  semcage::GreenKernel kernel;
  unsigned threads;
  Eigen::Index baseline_stride;  ///< the baseline runs on every k-th point, its time scaled by k
};

void BM_Green(benchmark::State& state, const GreenCase& c) {
  const Model& m = model(c.model);
  if (!m.ok) {
    state.SkipWithError(m.error.c_str());
    return;
  }
  const Eigen::Index np = m.points.rows();
  const MatrixX3d strided =
      c.baseline_stride > 1 ? semcage::bench::every_kth(m.points, c.baseline_stride) : MatrixX3d();
  const MatrixX3d& base_P = c.baseline_stride > 1 ? strided : m.points;
  const double base_scale = static_cast<double>(np) / static_cast<double>(base_P.rows());
  const double epsilon = baseline_epsilon(m.cage);
  semcage::GreenOptions options;
  options.threads = c.threads;
  options.kernel = c.kernel;
  semcage::bench::run_side_by_side(
      state, base_scale, evaluations(m),
      [&] {
        baseline::Result<double> r = baseline::green_coordinates<double>(base_P, m.cage, epsilon);
        benchmark::DoNotOptimize(r.phi.data());
        benchmark::DoNotOptimize(r.psi.data());
      },
      [&] {
        GreenCoordinates g = semcage::green_coordinates(m.points, m.cage, options);
        benchmark::DoNotOptimize(g.phi.data());
        benchmark::DoNotOptimize(g.psi.data());
      });
  state.counters["points"] = static_cast<double>(np);
  state.SetLabel(semcage::green_kernel_name(c.kernel == semcage::GreenKernel::automatic ? semcage::green_best_kernel()
                                                                                        : c.kernel));
}

void register_green(const std::string& family, const std::string& model_name, int iterations,
                    Eigen::Index baseline_stride, bool all_kernels) {
  semcage::bench::register_kernels(
      family, model_name, iterations, baseline_stride, all_kernels, BM_Green,
      semcage::bench::KernelApi<semcage::GreenKernel>{semcage::green_kernel_available, semcage::green_best_kernel,
                                                      semcage::green_kernel_name});
}

void register_benchmarks(bool large) {
  for (const char* name : {"critter", "hand", "bob", "teapot"}) register_green("BM_Green", name, 1, 1, false);
  register_green("BM_Green", "points:10000/cage:50", 3, 1, true);
  register_green("BM_Green", "points:10000/cage:200", 1, 1, true);
  register_green("BM_Green", "points:10000/cage:1000", 1, 10, true);
  if (large) {
    register_green("BM_GreenLarge", "points:1000000/cage:50", 1, 100, false);
    register_green("BM_GreenLarge", "points:1000000/cage:200", 1, 100, false);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool large = false;
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--benchmark_filter=", 19) == 0 && std::strstr(argv[i], "BM_GreenLarge")) large = true;
  register_benchmarks(large);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::vector<std::string> checked = {
      "critter", "hand", "bob", "teapot", "points:10000/cage:50", "points:10000/cage:200", "points:10000/cage:1000"};
  if (large) {
    checked.push_back("points:1000000/cage:50");
    checked.push_back("points:1000000/cage:200");
  }
  for (const std::string& name : checked) {
    const Model& m = model(name);
    if (m.ok) {
      if (m.points.rows() != m.all_points)
        std::fprintf(stderr, "Green case  %-24s %lld of %lld vertices inside the cage (the rest left out)\n",
                     name.c_str(), static_cast<long long>(m.points.rows()), static_cast<long long>(m.all_points));
      check_agreement(m);
    } else {
      std::fprintf(stderr, "Green check %-8s skipped: %s\n", name.c_str(), m.error.c_str());
    }
  }
  std::fprintf(stderr, "Green kernel: %s\n", semcage::green_kernel_name(semcage::green_best_kernel()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
