#pragma once
// A triangle mesh as two matrices, in the libigl convention: V is #V by 3 (double), F is #F by 3
// (int, 0-based, counter-clockwise seen from outside). Vertex and face order are meaningful:
// annotations refer to face indices and weights to vertex indices, so nothing reorders them.

#include <Eigen/Core>
#include <string>

namespace semcage {

using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // column-major: one column per axis
using MatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3>;

struct Mesh {
  MatrixX3d V;  ///< #V by 3 vertex positions
  MatrixX3i F;  ///< #F by 3 vertex indices into V

  Eigen::Index num_vertices() const { return V.rows(); }
  Eigen::Index num_faces() const { return F.rows(); }
};

/// Axis-aligned bounding box diagonal length of the rows of P (#P by 3); 0 for no points.
double bounding_box_diagonal(const MatrixX3d& P);

/// Area of each face: #F vector.
Eigen::VectorXd face_areas(const Mesh& mesh);

/// Area-weighted centroid of the surface (falls back to the vertex mean when the area is zero).
Eigen::Vector3d surface_centroid(const Mesh& mesh);

}  // namespace semcage
