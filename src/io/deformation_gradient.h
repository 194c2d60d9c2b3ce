#pragma once
// How one triangle's deformation moves the vectors attached to it, shared by the writers that keep
// an asset's normals and tangents (OBJ, glTF).
//
// With E = [b - a, c - a, unit normal] at rest and E' the same deformed, the triangle's
// deformation gradient is J = E' E^-1. A tangent (a vector along the surface) moves by J; a
// normal (a covector) by J^-T = E'^-T E^T. A rigid motion gives its rotation exactly; a stretch
// tilts a face's own normal to the stretched face's normal.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <optional>
#include <vector>

namespace semcage::io {

/// J^-T of the triangle (a, b, c) deformed to (a2, b2, c2); empty when either is degenerate.
inline std::optional<Eigen::Matrix3d> normal_transform(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                       const Eigen::Vector3d& c, const Eigen::Vector3d& a2,
                                                       const Eigen::Vector3d& b2, const Eigen::Vector3d& c2) {
  const Eigen::Vector3d n = (b - a).cross(c - a), n2 = (b2 - a2).cross(c2 - a2);
  if (!(n.norm() > 0) || !(n2.norm() > 0)) return std::nullopt;
  Eigen::Matrix3d E, E2;
  E << b - a, c - a, n.normalized();
  E2 << b2 - a2, c2 - a2, n2.normalized();
  Eigen::Matrix3d inverse;
  bool invertible = false;
  E2.transpose().computeInverseWithCheck(inverse, invertible);
  if (!invertible) return std::nullopt;
  return Eigen::Matrix3d(inverse * E.transpose());
}

/// J of the triangle (a, b, c) deformed to (a2, b2, c2); empty when either is degenerate.
inline std::optional<Eigen::Matrix3d> tangent_transform(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                        const Eigen::Vector3d& c, const Eigen::Vector3d& a2,
                                                        const Eigen::Vector3d& b2, const Eigen::Vector3d& c2) {
  const auto M = normal_transform(a, b, c, a2, b2, c2);
  if (!M) return std::nullopt;
  Eigen::Matrix3d J;
  bool invertible = false;
  M->transpose().computeInverseWithCheck(J, invertible);
  if (!invertible) return std::nullopt;
  return J;
}

/// Vectors attached to vertices -- normals (covector: J^-T) or tangents (J) -- each moved by the
/// gradient of every triangle around its vertex, averaged by the deformed triangles' areas, and
/// renormalised. `rest` and `deformed` are the vertices, `faces` index them; a vector whose
/// vertex is in no usable triangle (or that is zero or not finite) stays as it was.
inline std::vector<Eigen::Vector3d> moved_vertex_vectors(const std::vector<Eigen::Vector3d>& rest,
                                                         const std::vector<Eigen::Vector3d>& deformed,
                                                         const std::vector<std::array<int, 3>>& faces,
                                                         const std::vector<Eigen::Vector3d>& vectors, bool covector) {
  std::vector<Eigen::Vector3d> sum(vectors.size(), Eigen::Vector3d::Zero());
  for (const auto& [a, b, c] : faces) {
    const auto M = covector ? normal_transform(rest[a], rest[b], rest[c], deformed[a], deformed[b], deformed[c])
                            : tangent_transform(rest[a], rest[b], rest[c], deformed[a], deformed[b], deformed[c]);
    if (!M) continue;
    const double area = 0.5 * (deformed[b] - deformed[a]).cross(deformed[c] - deformed[a]).norm();
    for (const int v : {a, b, c})
      if (static_cast<std::size_t>(v) < vectors.size() && vectors[v].norm() > 0 && vectors[v].allFinite())
        sum[v] += area * (*M * vectors[v]).normalized();
  }
  std::vector<Eigen::Vector3d> out = vectors;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (sum[i].norm() > 0) out[i] = sum[i].normalized();
  return out;
}

}  // namespace semcage::io
