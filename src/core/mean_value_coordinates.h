#pragma once
// Mean value coordinates for closed triangle cages.
// T. Ju, S. Schaefer, J. Warren, "Mean value coordinates for closed triangular meshes",
// ACM SIGGRAPH 2005.

#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "core/mesh.h"

namespace semcage {

/// Dense cage weights, #V by #C, column-major. Row i holds the weights of mesh vertex i, so the
/// deformed mesh is V = W * C for cage positions C (#C by 3), and rows sum to 1.
using Weights = Eigen::MatrixXd;

struct MvcOptions {
  unsigned threads = 0;  ///< 0: all hardware threads
  /// Relative tolerance (times the cage's bounding box diagonal) under which a point counts as
  /// lying on a cage vertex, and under which the solid-angle tests declare it on a face.
  double epsilon = 1e-10;
  /// Called from the calling thread with (vertices done, total) now and then; may be empty.
  std::function<void(std::int64_t, std::int64_t)> progress;
};

/// Mean value coordinates of the points P (#P by 3) with respect to the closed triangle cage
/// (cage.V #C by 3, cage.F #CF by 3). Returns #P by #C weights with every row summing to 1 and
/// reproducing its point: W * cage.V = P (to rounding).
///
/// Robust everywhere in space: a point on a cage vertex gets the Lagrange weight (1 there, 0
/// elsewhere); a point on a face or edge gets that face's linear (barycentric) weights; points
/// outside the cage get the (well-defined) extension of MVC, which may be negative. The result is
/// finite for every finite input. Multithreaded over points.
Weights mean_value_coordinates(const MatrixX3d& P, const Mesh& cage, const MvcOptions& options = {});

/// The weights of one point, written into w (size #C). Scratch `u` and `d` must hold #C entries
/// (no allocation here, for per-frame use). `snap` is the absolute distance under which x counts
/// as a cage vertex (options.epsilon times the cage diagonal); `epsilon` is the angular tolerance.
/// Returns false when the point's weights could not be normalised (a degenerate cage), in which
/// case w holds the weights of the nearest cage vertex.
bool mean_value_coordinates_point(const Eigen::Vector3d& x, const Mesh& cage, double snap,
                                  double epsilon, double* w, Eigen::Vector3d* u, double* d);

}  // namespace semcage
