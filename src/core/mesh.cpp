#include "semcage/core/mesh.h"

#include <Eigen/Geometry>
#include <stdexcept>

namespace semcage {

std::string face_index_error(std::int64_t index, std::int64_t num_vertices, int base) {
  if (index >= base && index - base < num_vertices) return {};
  const std::string range =
      num_vertices == 0 ? "no vertices" : std::to_string(base) + ".." + std::to_string(base + num_vertices - 1);
  return "face index " + std::to_string(index) + " out of range (" + range + ")";
}

void check_face_indices(const Mesh& mesh, std::string_view what) {
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (std::string e = face_index_error(mesh.F(f, k), mesh.num_vertices()); !e.empty())
        throw std::invalid_argument(std::string(what) + " face " + std::to_string(f) + ": " + e);
}

double bounding_box_diagonal(const MatrixX3d& P) {
  if (P.rows() == 0) return 0.0;
  return (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
}

Eigen::VectorXd face_areas(const Mesh& mesh) {
  Eigen::VectorXd A(mesh.num_faces());
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    A(f) = 0.5 * (b - a).cross(c - a).norm();
  }
  return A;
}

Eigen::Vector3d surface_centroid(const Mesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0.0;
  const Eigen::VectorXd A = face_areas(mesh);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += mesh.V.row(mesh.F(f, k)).transpose();
    sum += A(f) * c / 3.0;
    total += A(f);
  }
  if (total > 0.0) return sum / total;
  if (mesh.num_vertices() == 0) return Eigen::Vector3d::Zero();
  return mesh.V.colwise().mean().transpose();
}

}  // namespace semcage
