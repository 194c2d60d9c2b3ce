#pragma once
// Sparse weights: every coordinate type gives each mesh vertex a weight for every cage vertex,
// but most are tiny (mean value coordinates decay with distance; harmonic ones vanish beyond
// their cell of influence). Dropping |w| < epsilon and renormalising each row keeps partition of
// unity, shrinks storage to the entries that matter and makes every product O(kept entries).
// What it costs is linear precision: the rest mesh is reproduced only approximately, which
// sparsify() measures and reports.

#include <cstddef>
#include <cstdint>

#include <Eigen/Sparse>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/core/mesh.h"

namespace semcage {

/// Row i: the kept weights of mesh vertex i (column indices increasing).
using SparseWeights = Eigen::SparseMatrix<double, Eigen::RowMajor, std::int64_t>;

/// What sparsify() kept and what it cost.
struct SparsifyReport {
  double epsilon = 0.0;
  std::size_t kept = 0, total = 0;  ///< entries kept, entries of the dense matrix
  std::size_t dense_rows = 0;       ///< rows kept whole: their small weights summed to nearly 0
  double max_error = 0.0;           ///< max over mesh vertices of |W_s C - W C| (model units)
  double diagonal = 0.0;            ///< of the rest mesh, for max_error / diagonal
  double share_kept() const { return total > 0 ? double(kept) / double(total) : 0.0; }
};

/// Drops the weights with |w| < epsilon from every row and scales what is left so that the row
/// sums to what it summed to before (1 for every partition of unity). A row whose kept weights
/// would sum to almost nothing (|sum| < 1e-3 of the row's absolute sum) is kept whole. W is #V by #C
/// and so is the result. With `cage` (#C by 3) and `rest_vertices` (W C, #V by 3) the report
/// includes the reproduction error. Throws std::invalid_argument unless epsilon is finite and >= 0.
SparseWeights sparsify(const Weights& W, double epsilon, SparsifyReport* report = nullptr,
                       const MatrixX3d* cage = nullptr, const MatrixX3d* rest_vertices = nullptr);

/// The dense matrix again (#V by #C, zeros where entries were dropped).
Weights densify(const SparseWeights& S);

}  // namespace semcage
