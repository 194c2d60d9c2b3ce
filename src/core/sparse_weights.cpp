#include "semcage/core/sparse_weights.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace semcage {

SparseWeights sparsify(const Weights& W, double epsilon, SparsifyReport* report, const MatrixX3d* cage,
                       const MatrixX3d* rest_vertices) {
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon))
    throw std::invalid_argument("sparsify: epsilon must be a finite number >= 0");
  const Eigen::Index n = W.rows(), m = W.cols();
  SparsifyReport r;
  r.epsilon = epsilon;
  r.total = static_cast<std::size_t>(n) * static_cast<std::size_t>(m);
  // Row by row, through row-major copies of a few rows at a time (W is column-major), in two
  // passes: the first decides each row (its scale, or kept whole) and counts what it keeps, so
  // the compressed rows are allocated once at their size; the second fills them.
  std::vector<double> scale(static_cast<std::size_t>(n), 1.0);
  std::vector<char> whole(static_cast<std::size_t>(n), 0);
  SparseWeights S(n, m);
  std::int64_t* starts = S.outerIndexPtr();
  starts[0] = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;
  constexpr Eigen::Index kRows = 256;
  for (Eigen::Index b = 0; b < n; b += kRows) {
    const Eigen::Index k = std::min(kRows, n - b);
    rows = W.middleRows(b, k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double* w = rows.row(i).data();
      double sum_all = 0.0, sum_abs = 0.0, sum_kept = 0.0;
      std::int64_t count = 0, nonzero = 0;
      for (Eigen::Index j = 0; j < m; ++j) {
        sum_all += w[j];
        sum_abs += std::abs(w[j]);
        nonzero += w[j] != 0.0;
        if (std::abs(w[j]) >= epsilon) {
          sum_kept += w[j];
          ++count;
        }
      }
      // A row whose kept weights would sum to almost nothing is kept whole.
      const bool keep_all = std::abs(sum_kept) < 1e-3 * sum_abs || count == 0;
      if (keep_all)
        ++r.dense_rows;
      else
        scale[static_cast<std::size_t>(b + i)] = sum_all / sum_kept;
      whole[static_cast<std::size_t>(b + i)] = keep_all;
      starts[b + i + 1] = starts[b + i] + (keep_all ? nonzero : count);
    }
  }
  S.resizeNonZeros(static_cast<Eigen::Index>(starts[n]));
  std::int64_t* columns = S.innerIndexPtr();
  double* values = S.valuePtr();
  for (Eigen::Index b = 0; b < n; b += kRows) {
    const Eigen::Index k = std::min(kRows, n - b);
    rows = W.middleRows(b, k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double* w = rows.row(i).data();
      const double f = scale[static_cast<std::size_t>(b + i)];
      const bool keep_all = whole[static_cast<std::size_t>(b + i)];
      std::int64_t out = starts[b + i];
      for (Eigen::Index j = 0; j < m; ++j)
        if (keep_all ? w[j] != 0.0 : std::abs(w[j]) >= epsilon) {
          columns[out] = j;
          values[out++] = keep_all ? w[j] : w[j] * f;
        }
    }
  }
  r.kept = static_cast<std::size_t>(S.nonZeros());
  if (cage != nullptr && rest_vertices != nullptr && n > 0) {
    const MatrixX3d V = S * *cage;
    r.max_error = (V - *rest_vertices).rowwise().norm().maxCoeff();
    r.diagonal = bounding_box_diagonal(*rest_vertices);
  }
  if (report != nullptr) *report = r;
  return S;
}

Weights densify(const SparseWeights& S) { return Weights(S); }

}  // namespace semcage
