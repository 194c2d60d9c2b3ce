#pragma once
// A triangle mesh as two matrices, in the libigl convention: V is #V by 3 (double), F is #F by 3
// (int, 0-based, counter-clockwise seen from outside). Vertex and face order are meaningful:
// annotations refer to face indices and weights to vertex indices, so nothing reorders them.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>

namespace semcage {

using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // column-major: one column per axis
using MatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3>;

struct Mesh {
  MatrixX3d V;  ///< #V by 3 vertex positions
  MatrixX3i F;  ///< #F by 3 vertex indices into V

  Eigen::Index num_vertices() const { return V.rows(); }
  Eigen::Index num_faces() const { return F.rows(); }
};

/// The one rule for a face corner: why `index` cannot name a vertex of a mesh with `num_vertices`
/// vertices, or "" when it can. Indices count from `base` (0 here and in OFF and PLY, 1 in OBJ), so
/// the message speaks the file's own numbers: "face index 80 out of range (0..69)". The readers add
/// the file and line; check_face_indices adds the face.
std::string face_index_error(std::int64_t index, std::int64_t num_vertices, int base = 0);

/// Checks every corner of mesh.F (#F by 3) against mesh.V (#V by 3) with face_index_error. A caller's
/// mistake, not the user's (the readers refuse such files with their line): throws
/// std::invalid_argument naming `what` and the face, "cage face 12: face index 80 out of range (0..69)".
void check_face_indices(const Mesh& mesh, std::string_view what);

/// Axis-aligned bounding box diagonal length of the rows of P (#P by 3); 0 for no points.
double bounding_box_diagonal(const MatrixX3d& P);

/// Area of each face: #F vector.
Eigen::VectorXd face_areas(const Mesh& mesh);

/// Area-weighted centroid of the surface (falls back to the vertex mean when the area is zero).
Eigen::Vector3d surface_centroid(const Mesh& mesh);

}  // namespace semcage
