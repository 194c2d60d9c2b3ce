#pragma once
// Checks that a cage is fit for cage-based deformation: a closed, manifold, consistently oriented
// triangle mesh without degenerate faces, that encloses the model.

#include <array>
#include <string>
#include <vector>

#include "semcage/core/mesh.h"

namespace semcage {

using Edge = std::array<int, 2>;  ///< vertex indices, smaller first

/// What check_cage found: each kind of defect and the elements that have it.
struct CageReport {
  std::vector<Edge> boundary_edges;        ///< used by one face only: the cage is not closed
  std::vector<Edge> nonmanifold_edges;     ///< used by three or more faces
  std::vector<int> nonmanifold_vertices;   ///< faces around them form more than one fan
  std::vector<Edge> misoriented_edges;     ///< two faces traverse them in the same direction
  std::vector<int> degenerate_faces;       ///< repeated corner or area below 1e-12 of diag^2
  std::vector<int> unreferenced_vertices;  ///< in no face (harmless to MVC, but suspicious)
  double signed_volume = 0.0;              ///< > 0 when faces point outward

  /// The defects one kind at a time; inside_out: the faces point inward (negative volume).
  bool closed() const { return boundary_edges.empty(); }
  bool manifold() const { return nonmanifold_edges.empty() && nonmanifold_vertices.empty(); }
  bool oriented() const { return misoriented_edges.empty(); }
  bool inside_out() const { return signed_volume < 0.0; }
  /// No defect that breaks mean value coordinates (unreferenced vertices are only reported).
  bool ok() const { return closed() && manifold() && oriented() && degenerate_faces.empty(); }
  /// One line per kind of defect, naming up to a few offending elements.
  std::vector<std::string> problems() const;
};

/// Topological and geometric checks of a cage (cage.V #C by 3, cage.F #CF by 3). Face indices must be in
/// [0, #C) (the readers check them); nothing else is assumed, and nothing is thrown.
CageReport check_cage(const Mesh& cage);

/// Generalized winding number of each point P (#P by 3) with respect to the triangle mesh:
/// #P vector, ~1 inside a closed outward mesh, ~0 outside (A. Jacobson, L. Kavan,
/// O. Sorkine-Hornung, "Robust inside-outside segmentation using generalized winding numbers",
/// SIGGRAPH 2013). Solid angles by A. Van Oosterom and J. Strackee (1983). Multithreaded (`threads`: 0
/// for all cores).
Eigen::VectorXd winding_numbers(const MatrixX3d& P, const Mesh& mesh, unsigned threads = 0);

/// Which points a cage encloses (check_enclosure).
struct EnclosureReport {
  Eigen::VectorXd winding;   ///< #P generalized winding numbers (sign-corrected for inside-out)
  std::vector<int> outside;  ///< points whose winding number is below 0.5
};

/// Which points of P (#P by 3) the cage (#C by 3, #CF by 3) leaves outside. Deformation still works
/// for them (MVC extends outside the cage) but they follow the cage less predictably, so users are told.
EnclosureReport check_enclosure(const MatrixX3d& P, const Mesh& cage, unsigned threads = 0);

}  // namespace semcage
