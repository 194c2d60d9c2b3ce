#pragma once
// Helpers shared by the coordinate benchmarks (bench_mean_value_coordinates.cpp and
// bench_green_coordinates.cpp): the generated cases, finding the models' files, timing and the
// counters of a baseline-against-semcage run. Benchmarks only; the tests keep their own
// builders (tests/test_support.h), as bench does not depend on tests/.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "semcage/core/mesh.h"

namespace semcage::bench {

// A torus around the z axis: radius R to the tube's centre, tube radius r(a, b) at major angle a
// and minor angle b; nu x nv vertices, 2 nu nv triangles facing outwards.
inline Mesh torus(int nu, int nv, double R, double r, double bump, double phase) {
  Mesh m;
  m.V.resize(nu * nv, 3);
  m.F.resize(2 * nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2.0 * std::numbers::pi * (i + phase) / nu, b = 2.0 * std::numbers::pi * (j + phase) / nv;
      const double t = r + bump * std::sin(5.0 * a) * std::cos(3.0 * b);
      m.V.row(i * nv + j) << (R + t * std::cos(b)) * std::cos(a), (R + t * std::cos(b)) * std::sin(a), t * std::sin(b);
    }
  int f = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      m.F.row(f++) << a, b, c;
      m.F.row(f++) << a, c, d;
    }
  return m;
}

struct GeneratedCase {
  std::string name;  ///< "points:P/cage:C"
  Mesh cage, mesh;
};

// Generated cases: the cage is a torus of tube radius 0.5 (C = nu x nv vertices: 50, 200 or
// 1000); the mesh (P = 10000 or 1000000 vertices) a bumpy torus of tube radius 0.3 +- 0.03
// inside it, its grid offset from the cage's.
inline GeneratedCase generated_case(int points, int cage_vertices) {
  GeneratedCase g;
  g.name = "points:" + std::to_string(points) + "/cage:" + std::to_string(cage_vertices);
  const std::map<int, std::pair<int, int>> cage_grid = {{50, {10, 5}}, {200, {20, 10}}, {1000, {50, 20}}};
  const std::map<int, std::pair<int, int>> mesh_grid = {{10000, {100, 100}}, {1000000, {1000, 1000}}};
  const auto [cu, cv] = cage_grid.at(cage_vertices);
  const auto [mu, mv] = mesh_grid.at(points);
  g.cage = torus(cu, cv, 1.0, 0.5, 0.0, 0.0);
  g.mesh = torus(mu, mv, 1.0, 0.3, 0.03, 0.37);
  return g;
}

// The files of a named model: the bundled sample "critter" (.off, in sample_dir) or one of the
// authors' seed models (.obj, in seed_dir), NAME and NAME_cage. False, with error saying which
// and where, when either is missing.
inline bool model_paths(const std::string& name, const char* sample_dir, const char* seed_dir, std::string& mesh_path,
                        std::string& cage_path, std::string& error) {
  const bool sample = name == "critter";
  const std::filesystem::path dir = sample ? sample_dir : seed_dir;
  const std::string ext = sample ? ".off" : ".obj";
  const std::filesystem::path mesh = dir / (name + ext), cage = dir / (name + "_cage" + ext);
  std::error_code ec;
  if (!std::filesystem::exists(mesh, ec) || !std::filesystem::exists(cage, ec)) {
    error = std::string(sample ? "sample data" : "seed data") + " not found at " + dir.string() + " (" +
            mesh.filename().string() + ", " + cage.filename().string() + ")";
    return false;
  }
  mesh_path = mesh.string(), cage_path = cage.string();
  return true;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The counters of a run of the baseline (base_s seconds in all) against semcage (fast_s) over
// the state's iterations, each of `evaluations` point-triangle pairs.
inline void report_speedup(benchmark::State& state, double base_s, double fast_s, double evaluations) {
  const double n = static_cast<double>(state.iterations());
  state.counters["baseline_ms"] = 1e3 * base_s / n;
  state.counters["fast_ms"] = 1e3 * fast_s / n;
  state.counters["speedup"] = base_s / fast_s;
  state.counters["evals_per_s"] = evaluations * n / fast_s;
}

// Every k-th row of P (k >= 1): the points a subsampled baseline runs on.
inline MatrixX3d every_kth(const MatrixX3d& P, Eigen::Index k) {
  MatrixX3d out((P.rows() + k - 1) / k, 3);
  for (Eigen::Index i = 0; i < out.rows(); ++i) out.row(i) = P.row(i * k);
  return out;
}

// The baseline and semcage side by side: each iteration runs baseline() (its time multiplied by
// base_scale, for a subsampled baseline) then fast() (the iteration's time), each keeping what
// it computed from being optimised away; then the counters of report_speedup.
template <class Baseline, class Fast>
void run_side_by_side(benchmark::State& state, double base_scale, double evaluations, Baseline&& baseline,
                      Fast&& fast) {
  double base_s = 0.0, fast_s = 0.0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    baseline();
    benchmark::ClobberMemory();
    base_s += seconds_since(t0) * base_scale;
    t0 = std::chrono::steady_clock::now();
    fast();
    benchmark::ClobberMemory();
    const double t = seconds_since(t0);
    fast_s += t;
    state.SetIterationTime(t);
  }
  report_speedup(state, base_s, fast_s, evaluations);
}

// Functions of one kind of coordinates' kernels (MvcKernel, GreenKernel).
template <class Kernel>
struct KernelApi {
  bool (*available)(Kernel);
  Kernel (*best)();
  const char* (*name)(Kernel);
};

// Registers bm as FAMILY/MODEL/kernel:K/threads:T for the automatic kernel on 1 and 2 threads and,
// with all_kernels, for every other kernel of the CPU among avx2, portable and reference on one;
// Case is {model name, kernel, threads, baseline stride}.
template <class Kernel, class Case>
void register_kernels(const std::string& family, const std::string& model_name, int iterations,
                      Eigen::Index baseline_stride, bool all_kernels, void (*bm)(benchmark::State&, const Case&),
                      const KernelApi<Kernel>& api) {
  std::vector<std::pair<Kernel, unsigned>> variants = {{Kernel::automatic, 1}, {Kernel::automatic, 2}};
  if (all_kernels) {
    for (Kernel k : {Kernel::avx2, Kernel::portable, Kernel::reference})
      if (api.available(k) && k != api.best()) variants.emplace_back(k, 1);
  }
  for (const auto& [kernel, threads] : variants) {
    const std::string name =
        family + "/" + model_name + "/kernel:" + api.name(kernel) + "/threads:" + std::to_string(threads);
    benchmark::RegisterBenchmark(name.c_str(), bm, Case{model_name, kernel, threads, baseline_stride})
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(iterations);
  }
}

}  // namespace semcage::bench
