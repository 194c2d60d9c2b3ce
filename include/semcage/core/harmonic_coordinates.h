#pragma once
// Harmonic coordinates for closed triangle cages, on a regular grid.
// P. Joshi, M. Meyer, T. DeRose, B. Green, T. Sanocki, "Harmonic coordinates for character
// articulation", ACM Transactions on Graphics 26(3) (SIGGRAPH 2007), §3 (the coordinates as
// solutions of Laplace's equation with the cage's piecewise-linear boundary values) and §4 (their
// computation by finite differences on a regular grid, interior/boundary/exterior cells).
//
// The weight of cage vertex c is the harmonic function h_c in the cage's interior that equals,
// on the cage, the piecewise-linear "hat" function of c (1 at c, 0 at the other vertices, linear
// on each triangle). Unlike mean value coordinates the weights are non-negative (maximum
// principle) and fall to zero across concave parts of the cage (locality through the interior,
// not through space). Linear precision holds only up to the grid's discretisation (see below).

#include <Eigen/Core>
#include <cstddef>

#include "semcage/core/mesh.h"

namespace semcage {

struct HarmonicOptions {
  int resolution = 64;      ///< grid cells along the longest side of the cage's bounding box (>= 4)
  double tolerance = 1e-8;  ///< relative residual (inf norm) the solve must reach, per column
  unsigned threads = 0;     ///< 0: all hardware threads
};

/// What the solve did, for tests, logs and benchmarks.
struct HarmonicReport {
  int nx = 0, ny = 0, nz = 0;      ///< grid nodes along x, y, z (the grid has nx * ny * nz nodes)
  std::size_t interior_cells = 0;  ///< nodes inside the cage whose values the Laplace solve finds
  std::size_t boundary_cells = 0;  ///< Dirichlet nodes: within sqrt(3)/2 cells of the cage surface
  int iterations = 0;              ///< conjugate gradient iterations of the slowest column
  double solve_seconds = 0.0;      ///< factorisation and solves (not grid set-up or evaluation)
  double max_residual = 0.0;       ///< max over columns of |A x - b|_inf / |b|_inf after the solve
};

/// Harmonic coordinates of points with respect to a closed, outward-facing triangle cage.
///   P        #P by 3 points (anywhere: see "Outside the cage" below)
///   cage     cage.V #C by 3 vertex positions, cage.F #F by 3 vertex indices into cage.V
///            (counter-clockwise seen from outside)
///   options  grid resolution (>= 4), solver tolerance, threads
///   report   if not null, receives the grid size, unknowns, iterations, residual and solve time
/// Returns W, #P by #C weights (column-major), so that the deformed points are W * C' for
/// deformed cage positions C' (#C by 3).
///
/// Method (the paper's §4): a grid of cubic cells of side h = (longest bounding box side) /
/// resolution over the cage's bounding box, grown by two cells on every side. Grid nodes within
/// sqrt(3)/2 h of the cage surface (those whose cell may touch it) are boundary nodes; each gets
/// the cage's boundary function at its closest point on the cage, the barycentric combination of
/// that triangle's corner indicators. The other nodes are split by the boundary band into
/// connected regions, each inside or outside by the generalized winding number of one of its
/// nodes. On the inside nodes the discrete Laplace equation (7-point stencil) is solved with the
/// boundary nodes as Dirichlet values: one incomplete Cholesky factorisation shared by all #C
/// right-hand sides, each solved by preconditioned conjugate gradients (column blocks in
/// parallel) until its residual is below `tolerance`. P is evaluated by trilinear interpolation
/// of the node values.
///
/// Properties: every weight is >= 0 up to rounding (discrete maximum principle) and every row
/// sums to 1 up to the solve's accuracy (measured: |row sum - 1| from 10 to 30 times `tolerance`,
/// growing with the resolution). Reproduction W * cage.V = P holds only up to the
/// discretisation: for a point inside the cage |W * cage.V - p| <= sqrt(3) h (the boundary
/// nodes are at most that far from the points whose values they hold, and the 7-point stencil
/// and trilinear interpolation both reproduce linear functions exactly), so the error falls
/// linearly with the resolution.
///
/// Outside the cage: a point of a cell whose eight nodes all have values (which includes every
/// point inside the cage and those within about one cell outside it) is interpolated; any other
/// point, including points outside the grid, gets the boundary function at its closest point on
/// the cage (weights >= 0 that sum to 1, constant along the cage's normals; not reproducing).
///
/// Cost: the grid has about resolution^3 * (box volume / longest side^3) nodes; memory and
/// time grow with that count times #C (measured on 2 threads: the critter sample's 42-vertex
/// cage at resolution 64, 60k unknowns, 2.7 s; the seed hand's 70-vertex cage at 128, 71k
/// unknowns, about 8 s; PCG needs O(resolution) iterations).
///
/// Throws std::invalid_argument for a caller's mistake: an empty cage, a non-finite cage
/// coordinate, a cage whose bounding box has zero size, a resolution below 4, or a grid too large
/// for 32-bit node indices ("harmonic_coordinates: grid resolution 3 is below 4 cells"); a face
/// index out of range as check_face_indices does ("cage face 3: face index 8 out of range
/// (0..7)"). Throws InputError (from require_memory, "harmonic_coordinates: ...") when the grid or
/// the solve would not fit in the available memory (the message names the grid size and what it
/// needs), and std::runtime_error should the Laplace matrix's incomplete factorisation fail (it is
/// SPD, so this is not expected).
Eigen::MatrixXd harmonic_coordinates(const MatrixX3d& P, const Mesh& cage, const HarmonicOptions& options = {},
                                     HarmonicReport* report = nullptr);

}  // namespace semcage
