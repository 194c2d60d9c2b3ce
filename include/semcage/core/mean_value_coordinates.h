#pragma once
// Mean value coordinates for closed triangle cages.
// T. Ju, S. Schaefer, J. Warren, "Mean value coordinates for closed triangular meshes",
// ACM SIGGRAPH 2005.

#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "semcage/core/mesh.h"

namespace semcage {

/// Dense cage weights, #V by #C, column-major. Row i holds the weights of mesh vertex i, so the
/// deformed mesh is V = W * C for cage positions C (#C by 3), and rows sum to 1.
using Weights = Eigen::MatrixXd;

/// Which implementation computes the weights. All give the same coordinates to rounding (the
/// tests hold the kernels to 4e-12 of a row's l1 norm from the reference path, typically 1e-14);
/// they differ in speed (docs/performance.md).
enum class MvcKernel {
  automatic,  ///< the widest SIMD kernel this CPU runs (checked at run time)
  reference,  ///< mean_value_coordinates_point for every point: the robust scalar path
  portable,   ///< the blocked kernel in plain C++, one point at a time (any CPU)
  avx2,       ///< the blocked kernel on 4 points at a time (x86-64 with AVX2 and FMA)
  avx512,     ///< the blocked kernel on 8 points at a time (x86-64 with AVX-512F)
};

/// Whether this CPU (and this build) runs `kernel`; automatic, reference and portable always do.
bool mvc_kernel_available(MvcKernel kernel);

/// The kernel that `automatic` resolves to on this CPU.
MvcKernel mvc_best_kernel();

/// "automatic", "reference", "portable", "avx2" or "avx512".
const char* mvc_kernel_name(MvcKernel kernel);

struct MvcOptions {
  unsigned threads = 0;  ///< 0: all hardware threads
  /// Relative tolerance (times the cage's bounding box diagonal) under which a point counts as
  /// lying on a cage vertex, and under which the solid-angle tests declare it on a face.
  double epsilon = 1e-10;
  /// Called from the calling thread with (vertices done, total) now and then; may be empty.
  std::function<void(std::int64_t, std::int64_t)> progress;
  /// For tests and benchmarks; a kernel the CPU lacks falls back to mvc_best_kernel().
  MvcKernel kernel = MvcKernel::automatic;
};

/// Mean value coordinates of the points P (#P by 3) with respect to the closed triangle cage
/// (cage.V #C by 3, cage.F #CF by 3). Returns #P by #C weights with every row summing to 1 and
/// reproducing its point: W * cage.V = P (to rounding).
///
/// Robust everywhere in space: a point on a cage vertex gets the Lagrange weight (1 there, 0
/// elsewhere); a point on a face or edge gets that face's linear (barycentric) weights; points
/// outside the cage get the (well-defined) extension of MVC, which may be negative. The result is
/// finite for every finite input. Multithreaded over points.
///
/// The blocked kernels evaluate a block of points against each cage triangle with branch-free
/// SIMD arithmetic (one arctangent per cage edge and point, no other transcendental); a
/// (point, triangle) pair that is close to degenerate -- the point near the triangle's plane or
/// near one of its edges -- and every point near a cage vertex or on a triangle go to the robust
/// scalar path, so the result near the cage is that of mean_value_coordinates_point.
Weights mean_value_coordinates(const MatrixX3d& P, const Mesh& cage, const MvcOptions& options = {});

/// The weights of one point, written into w (size #C). Scratch `u` and `d` must hold #C entries
/// (no allocation here, for per-frame use). `snap` is the absolute distance under which x counts
/// as a cage vertex (options.epsilon times the cage diagonal); `epsilon` is the angular tolerance.
/// Returns false when the point's weights could not be normalised (a degenerate cage), in which
/// case w holds the weights of the nearest cage vertex.
bool mean_value_coordinates_point(const Eigen::Vector3d& x, const Mesh& cage, double snap, double epsilon, double* w,
                                  Eigen::Vector3d* u, double* d);

}  // namespace semcage
