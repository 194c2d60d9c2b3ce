#pragma once
// The control points of a part (Scalas et al. 2020, §4.2.2): cage vertex j belongs to part A when
// some vertex i of A's triangles has W(i, j) > tau.
//
// Negative weights (MVC in concave cages) are compared as they are, signed: a cage vertex whose
// weights on a part are all negative or small never belongs to it, because moving it would move
// the part the other way, which is not what "the control points of the thumb" means. With the
// thresholds kept in [0, 1], a negative weight never makes a cage vertex a control point.

#include <optional>
#include <vector>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/core/parts.h"
#include "semcage/core/weight_matrix.h"

namespace semcage {

/// The authors' automatic threshold: min over cage vertices j of (max over mesh vertices i of
/// W(i, j)), so that every cage vertex belongs at least to the root (the whole object). Because
/// membership is strict (W > tau), the value returned is the next double below that min-max.
/// W is #V by #C; 0 for an empty W.
double automatic_threshold(const WeightMatrix& W);

/// For each part and cage vertex, the largest weight of that cage vertex over the part's
/// vertices: #parts by #C (W is #V by #C; -inf for a part without vertices). Computed once, it answers
/// "control points at tau" for any tau in O(#C), so a threshold slider can recolour live.
Eigen::MatrixXd part_influence(const WeightMatrix& W, const PartHierarchy& hierarchy);

/// Cage vertices j with influence(part, j) > tau, ascending. `influence` from part_influence (#parts
/// by #C), `part` in [0, #parts).
std::vector<int> control_points(const Eigen::MatrixXd& influence, int part, double tau);

/// The global threshold and optional per-part overrides.
struct Thresholds {
  double global = 0.0;
  std::vector<std::optional<double>> per_part;  ///< indexed by part; empty or nullopt: global
  /// The threshold of `part`: its override when it has one, else the global one.
  double of(int part) const {
    return part >= 0 && static_cast<std::size_t>(part) < per_part.size() && per_part[part] ? *per_part[part] : global;
  }
};

}  // namespace semcage
