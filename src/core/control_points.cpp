#include "semcage/core/control_points.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semcage {

double automatic_threshold(const WeightMatrix& W) {
  if (W.empty()) return 0.0;
  // Membership is strict (W > tau), so the min-max itself would exclude its own cage vertex:
  // step one ulp below it.
  const double min_max = W.column_max().minCoeff();
  return std::nextafter(min_max, -std::numeric_limits<double>::infinity());
}

Eigen::MatrixXd part_influence(const WeightMatrix& W, const PartHierarchy& hierarchy) {
  const auto np = static_cast<Eigen::Index>(hierarchy.parts.size());
  Eigen::MatrixXd influence = Eigen::MatrixXd::Constant(np, W.cols(), -std::numeric_limits<double>::infinity());
  for (Eigen::Index p = 0; p < np; ++p) {
    const auto& vertices = hierarchy.parts[static_cast<std::size_t>(p)].vertices;
    auto row = influence.row(p);
    switch (W.storage()) {
      case WeightStorage::Double:
        for (const int i : vertices) row = row.cwiseMax(W.as_double().row(i));
        break;
      case WeightStorage::Float:
        for (const int i : vertices) row = row.cwiseMax(W.as_float().row(i).cast<double>());
        break;
      case WeightStorage::Sparse: {
        // Entries not stored are 0: a part with a row that lacks column j has influence >= 0 there.
        std::vector<Eigen::Index> count(static_cast<std::size_t>(W.cols()), 0);
        for (const int i : vertices)
          for (SparseWeights::InnerIterator it(W.as_sparse(), i); it; ++it) {
            row(it.col()) = std::max(row(it.col()), it.value());
            ++count[static_cast<std::size_t>(it.col())];
          }
        for (Eigen::Index j = 0; j < W.cols(); ++j)
          if (count[static_cast<std::size_t>(j)] < static_cast<Eigen::Index>(vertices.size()))
            row(j) = std::max(row(j), 0.0);
        break;
      }
    }
  }
  return influence;
}

std::vector<int> control_points(const Eigen::MatrixXd& influence, int part, double tau) {
  std::vector<int> out;
  for (Eigen::Index j = 0; j < influence.cols(); ++j)
    if (influence(part, j) > tau) out.push_back(static_cast<int>(j));
  return out;
}

}  // namespace semcage
