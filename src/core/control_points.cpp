#include "core/control_points.h"

#include <cmath>
#include <limits>

namespace semcage {

double automatic_threshold(const Weights& W) {
  if (W.size() == 0) return 0.0;
  // Membership is strict (W > tau), so the min-max itself would exclude its own cage vertex:
  // step one ulp below it.
  const double min_max = W.colwise().maxCoeff().minCoeff();
  return std::nextafter(min_max, -std::numeric_limits<double>::infinity());
}

Eigen::MatrixXd part_influence(const Weights& W, const PartHierarchy& hierarchy) {
  const auto np = static_cast<Eigen::Index>(hierarchy.parts.size());
  Eigen::MatrixXd influence =
      Eigen::MatrixXd::Constant(np, W.cols(), -std::numeric_limits<double>::infinity());
  for (Eigen::Index p = 0; p < np; ++p)
    for (const int i : hierarchy.parts[static_cast<std::size_t>(p)].vertices)
      influence.row(p) = influence.row(p).cwiseMax(W.row(i));
  return influence;
}

std::vector<int> control_points(const Eigen::MatrixXd& influence, int part, double tau) {
  std::vector<int> out;
  for (Eigen::Index j = 0; j < influence.cols(); ++j)
    if (influence(part, j) > tau) out.push_back(static_cast<int>(j));
  return out;
}

}  // namespace semcage
