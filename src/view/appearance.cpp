#include "semcage/view/appearance.h"

#include <algorithm>
#include <cmath>

namespace semcage::view {

std::vector<int> face_parts_at_level(const PartHierarchy& parts, int level, Eigen::Index num_faces) {
  std::vector<int> out(static_cast<std::size_t>(num_faces), -1);
  for (const int p : parts.parts_at_level(level))
    for (const int f : parts.parts[static_cast<std::size_t>(p)].triangles) out[static_cast<std::size_t>(f)] = p;
  return out;
}

Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> face_colors(const EditSession& session,
                                                           const AppearanceOptions& options) {
  const PartHierarchy& h = session.parts();
  const std::vector<int> part_of = face_parts_at_level(h, session.level(), session.rest_mesh().num_faces());
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> colors(static_cast<Eigen::Index>(part_of.size()), 3);
  for (std::size_t f = 0; f < part_of.size(); ++f) {
    const Rgb& c = part_of[f] < 0 ? options.unannotated : h.parts[static_cast<std::size_t>(part_of[f])].color;
    for (int k = 0; k < 3; ++k) colors(static_cast<Eigen::Index>(f), k) = c[static_cast<std::size_t>(k)];
  }
  return colors;
}

std::vector<ControlPointLook> control_point_looks(const EditSession& session, const AppearanceOptions& options) {
  const auto nc = static_cast<std::size_t>(session.rest_cage().num_vertices());
  std::vector<std::array<double, 3>> sum(nc, {0, 0, 0});
  std::vector<int> count(nc, 0);
  for (const int p : session.parts().parts_at_level(session.level())) {
    const Rgb& c = session.parts().parts[static_cast<std::size_t>(p)].color;
    for (const int j : session.control_points_of(p)) {
      for (int k = 0; k < 3; ++k)
        sum[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] += c[static_cast<std::size_t>(k)];
      ++count[static_cast<std::size_t>(j)];
    }
  }
  std::vector<ControlPointLook> looks(nc);
  for (std::size_t j = 0; j < nc; ++j) {
    if (count[j] == 0) {
      looks[j].color = options.free_point;
      continue;
    }
    for (int k = 0; k < 3; ++k)
      looks[j].color[static_cast<std::size_t>(k)] =
          static_cast<std::uint8_t>(std::lround(sum[j][static_cast<std::size_t>(k)] / count[j]));
  }
  const Hover& hover = session.hover();
  std::vector<int> hovered;
  if (hover.kind == Hover::Kind::Point) hovered = {hover.index};
  if (hover.kind == Hover::Kind::Part) hovered = session.control_points_of(hover.index);
  for (const int j : hovered) {
    looks[static_cast<std::size_t>(j)].state = PointState::Hovered;
    looks[static_cast<std::size_t>(j)].mark_occluded = true;
  }
  for (const int j : session.selection()) {
    looks[static_cast<std::size_t>(j)].state = PointState::Selected;
    looks[static_cast<std::size_t>(j)].mark_occluded = true;
  }
  return looks;
}

Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> weight_heat_map(const WeightMatrix& W, int control_point) {
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> colors(W.rows(), 3);
  const Eigen::VectorXd column = W.col(control_point);
  // Separate scales: negative MVC weights are small beside the positive ones, and they are the
  // ones users need to see.
  const double pos = std::max(column.size() ? column.maxCoeff() : 0.0, 1e-300);
  const double neg = std::max(column.size() ? -column.minCoeff() : 0.0, 1e-300);
  for (Eigen::Index i = 0; i < W.rows(); ++i) {
    const double w = column(i);
    const double t = w >= 0 ? std::min(w / pos, 1.0) : std::max(w / neg, -1.0);
    // white at 0, red at the largest weight, blue at the most negative one
    const double r = t >= 0 ? 1.0 : 1.0 + t, g = 1.0 - std::abs(t), b = t <= 0 ? 1.0 : 1.0 - t;
    colors(i, 0) = static_cast<std::uint8_t>(std::lround(255 * r));
    colors(i, 1) = static_cast<std::uint8_t>(std::lround(255 * g));
    colors(i, 2) = static_cast<std::uint8_t>(std::lround(255 * b));
  }
  return colors;
}

}  // namespace semcage::view
