#pragma once
// Automatic cage generation: from any triangle mesh (holes, open boundaries, several components
// and triangle soups included) a closed, manifold, outward-oriented, coarse triangle cage with a
// chosen number of vertices that encloses every vertex of the mesh.
//
// This header is CGAL-free; the implementation (src/cage/auto_cage.cpp) is the one translation
// unit of the project that includes CGAL. It is built only when CGAL 5.5 and Eigen are found
// (target semcage_cage).
//
// Method: an alpha wrap of the input at a small offset (C. Portaneri, M. Rouxel-Labbe, M. Hemmer,
// D. Cohen-Steiner, P. Alliez, "Alpha wrapping with an offset", SIGGRAPH 2022) gives a watertight,
// manifold envelope; Garland-Heckbert edge collapses (M. Garland, P. Heckbert, "Surface
// simplification using quadric error metrics", SIGGRAPH 1997) coarsen it to the target vertex
// count, each collapse guarded so that it cannot uncover a mesh vertex (the change of generalized
// winding number it causes is the winding number of the closed patch of old minus new faces, so it
// is computed exactly and locally), cannot bring the cage nearer than a clearance to a mesh vertex
// and cannot make the cage intersect itself. A rejected Garland-Heckbert placement is retried
// pushed outward. Then, under the same guards, the cage vertices are drawn toward the mesh. If the guards stall above
// the target, the mesh is re-wrapped with a larger offset (more room to coarsen) and simplified again.

#include <array>
#include <string>
#include <vector>

#include "semcage/core/mesh.h"

namespace semcage {

/// How make_cage wraps and coarsens; the defaults are safe for any mesh.
struct AutoCageOptions {
  int target_vertices = 100;  ///< vertices of the cage; 4 at least (30 to 1000 is the useful range)
  /// Alpha of the wrap as a fraction of the bounding-box diagonal; smaller follows the mesh into
  /// narrower gaps (between fingers) but is slower. <= 0: chosen from target_vertices
  /// (1/(2 sqrt(target)), clamped to [1/60, 1/12]).
  double alpha = 0.0;
  /// Distance the wrap keeps from the mesh, as a fraction of the diagonal; <= 0: alpha / 8.
  /// The cage keeps at least half of it (clearance) from every mesh vertex.
  double offset = 0.0;
  /// Passes that move each cage vertex toward the mesh as far as the guards allow (0: none).
  int tighten_iterations = 3;
  int max_attempts = 3;  ///< wraps tried, the offset doubling each time, before giving up
  /// Accept a cage with up to this fraction more vertices than the target when the guards stall.
  double vertex_tolerance = 0.1;
  unsigned threads = 0;  ///< for the winding-number checks (0: all cores)
};

/// A cage and how well it encloses and fits the mesh.
struct AutoCageResult {
  Mesh cage;                 ///< #C by 3 vertices, #CF by 3 faces, outward
  int vertices = 0;          ///< #C
  double min_winding = 0.0;  ///< smallest generalized winding number of a mesh vertex (> 0.5)
  int vertices_outside = 0;  ///< mesh vertices with winding number below 0.5 (0 on success)
  double diagonal = 0.0;     ///< bounding-box diagonal of the mesh, the unit of the *_relative figures
  /// One-sided Hausdorff distance from the cage surface (dense samples) to the mesh surface, model
  /// units: how far the cage strays from the model at worst.
  double max_distance_to_mesh = 0.0;
  double mean_distance = 0.0;  ///< area-weighted mean of the same distance, model units
  double max_distance_relative() const { return diagonal > 0 ? max_distance_to_mesh / diagonal : 0.0; }
  double mean_distance_relative() const { return diagonal > 0 ? mean_distance / diagonal : 0.0; }
  double alpha = 0.0;              ///< alpha of the wrap that was used, model units
  double offset = 0.0;             ///< its offset, model units
  int attempts = 0;                ///< wraps made
  double seconds = 0.0;            ///< wall time of make_cage
  std::vector<std::string> notes;  ///< what the user should know (open boundaries, retries, ...)
};

/// A cage for `mesh` (mesh.V #V by 3, mesh.F #F by 3). The result is closed, manifold, consistently
/// outward oriented (check_cage(...).ok(), positive volume), free of self-intersections, and every
/// vertex of the mesh that a face references has winding number > 0.5 with respect to it.
///
/// Throws InputError (file "<mesh>") for bad input: no faces, face indices out of range,
/// non-finite coordinates, no face with area, a target below 4, or a target the guards cannot
/// reach (the message gives the smallest count that was reached). Throws std::runtime_error if a
/// cage cannot be made for another reason (the message says which check failed). The API knows no
/// file name: a caller that read the mesh from one rethrows InputError(path, e.detail()), as
/// `semcage cage` does.
AutoCageResult make_cage(const Mesh& mesh, const AutoCageOptions& options = {});

/// Pairs of faces of `cage` that intersect (beyond a shared vertex or edge), at most `max_pairs`
/// (each pair ascending). Empty too when the faces cannot form a manifold surface (check_cage
/// reports that) or index out of range. cage.V is #C by 3, cage.F #CF by 3.
std::vector<std::array<int, 2>> self_intersections(const Mesh& cage, std::size_t max_pairs = 10);

}  // namespace semcage
