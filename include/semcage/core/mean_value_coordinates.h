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
/// Throws nothing.
bool mvc_kernel_available(MvcKernel kernel);

/// The kernel that `automatic` resolves to on this CPU (avx512, avx2 or portable). Throws nothing.
MvcKernel mvc_best_kernel();

/// "automatic", "reference", "portable", "avx2" or "avx512" (a static string). Throws nothing.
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

/// Mean value coordinates of points with respect to a closed triangle cage.
///   P        #P by 3 points (anywhere in space)
///   cage     cage.V #C by 3 vertex positions, cage.F #F by 3 vertex indices into cage.V
///   options  threads, the on-the-cage tolerance, a progress callback, the kernel
/// Returns W, #P by #C weights (column-major) with every row summing to 1 and reproducing its
/// point: W * cage.V = P (to rounding).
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
///
/// Throws std::invalid_argument (check_face_indices, "cage face 3: face index 8 out of range
/// (0..7)") when a face index is out of range, checked once per call before any point.
Weights mean_value_coordinates(const MatrixX3d& P, const Mesh& cage, const MvcOptions& options = {});

/// The weights of one point, on the robust scalar path.
///   x        the point
///   cage     cage.V #C by 3 vertex positions, cage.F #F by 3 vertex indices into cage.V
///   snap     the absolute distance under which x counts as a cage vertex or on a face
///            (options.epsilon times the cage diagonal)
///   epsilon  the angular tolerance (options.epsilon)
///   w        out: #C weights, summing to 1
///   u, d     scratch of #C entries each (no allocation here, for per-frame use)
/// Returns false when the point's weights could not be normalised (a degenerate cage), in which
/// case w holds the weights of the nearest cage vertex.
/// Throws std::invalid_argument (check_face_indices) when a face index is out of range: an O(#F)
/// check on every call, the order of the call's own work; mean_value_coordinates checks once for
/// all its points.
bool mean_value_coordinates_point(const Eigen::Vector3d& x, const Mesh& cage, double snap, double epsilon, double* w,
                                  Eigen::Vector3d* u, double* d);

}  // namespace semcage
