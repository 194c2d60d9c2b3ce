#pragma once
// Green coordinates for closed triangle cages.
// Y. Lipman, D. Levin, D. Cohen-Or, "Green Coordinates", ACM Transactions on Graphics 27(3)
// (SIGGRAPH 2008), §3 (the coordinates from Green's third identity), §4 (the 3D closed form,
// Algorithm 1, and the stretch factors s(t) of the deformed faces).
//
// A point η inside the cage is written as
//     η = Σ_i φ_i(η) v_i + Σ_j ψ_j(η) n(t_j),
// v_i the cage vertices, n(t_j) the outward unit normals of its triangles t_j, and deformed as
//     η' = Σ_i φ_i(η) v'_i + Σ_j ψ_j(η) s_j n(t'_j).
// The map is exactly invariant to similarities of the cage (rotation, uniform scale,
// translation) and quasi-conformal for other deformations: unlike mean value coordinates it does
// not follow a general affine map of the cage.

#include <Eigen/Core>

#include "semcage/core/mesh.h"

namespace semcage {

/// Green coordinates of #P points with respect to a cage with #C vertices and #F triangles.
struct GreenCoordinates {
  Eigen::MatrixXd phi;  ///< #P by #C vertex weights φ (column-major); rows sum to 1 inside the cage
  Eigen::MatrixXd psi;  ///< #P by #F face weights ψ (column-major); positive
};

/// Which implementation computes the coordinates. All evaluate the same closed form and agree to
/// rounding (the tests hold the kernels to 1e-12 of a row's largest entry from the reference
/// path); they differ in speed (docs/performance.md).
enum class GreenKernel {
  automatic,  ///< the widest SIMD kernel this CPU runs (checked at run time)
  reference,  ///< the scalar closed form, one point and one triangle at a time
  portable,   ///< the blocked kernel in plain C++, one point at a time (any CPU)
  avx2,       ///< the blocked kernel on 4 points at a time (x86-64 with AVX2 and FMA)
  avx512,     ///< the blocked kernel on 8 points at a time (x86-64 with AVX-512F)
};

/// Whether this CPU (and this build) runs `kernel`; automatic, reference and portable always do.
/// Throws nothing.
bool green_kernel_available(GreenKernel kernel);

/// The kernel that `automatic` resolves to on this CPU (avx512, avx2 or portable). Throws nothing.
GreenKernel green_best_kernel();

/// "automatic", "reference", "portable", "avx2" or "avx512" (a static string). Throws nothing.
const char* green_kernel_name(GreenKernel kernel);

struct GreenOptions {
  unsigned threads = 0;  ///< 0: all hardware threads
  /// For tests and benchmarks; a kernel the CPU lacks falls back to green_best_kernel().
  GreenKernel kernel = GreenKernel::automatic;
};

/// Green coordinates of points inside a closed, outward-facing triangle cage.
///   P        #P by 3 points (inside the cage: see below)
///   cage     cage.V #C by 3 vertex positions, cage.F #F by 3 vertex indices into cage.V
///            (counter-clockwise seen from outside, signed volume > 0 as check_cage reports)
///   threads  worker threads, 0: all hardware threads
/// Returns phi (#P by #C) and psi (#P by #F). For every point strictly inside,
/// phi * cage.V + psi * N = P to rounding, N (#F by 3) the cage's outward unit face normals, and
/// every row of phi sums to 1.
///
/// Inside only: the paper's exterior extension (§3.3, analytic continuation through a face) is
/// not implemented. A point outside the cage gets the raw Green integrals, whose phi rows sum to
/// about 0 and which reproduce about the origin, not the point: such points are NOT reproduced
/// and should be found first (check_enclosure) and handled by another method. An inside-out cage
/// (signed volume < 0, CageReport::inside_out) negates phi: rows sum to -1 and phi * cage.V +
/// psi * N = -P, so reverse its faces first.
///
/// Near the cage: the integrals are evaluated in a closed form (per-edge logarithms and the
/// triangle's solid angle, see the .cpp) that keeps full accuracy as a point approaches a face's
/// plane, inside or outside the face, where the paper's Algorithm 1 divides by quantities that
/// vanish there. A point within 1e-14 of the cage diagonal (rounding) of a face's plane counts as on the
/// inner side of it, so a point on a face gets the limit from inside (and is reproduced). A point
/// exactly on a cage edge or vertex gets finite weights that do not reproduce it (the limit there
/// depends on the direction of approach, split between the faces around it).
///
/// A zero-area cage triangle contributes nothing (its psi column is 0). Multithreaded over points.
/// Computed by the widest SIMD kernel of this CPU (GreenKernel::automatic): blocks of points
/// through the cage with branch-free vector arithmetic; a point near a cage vertex, edge or
/// face's plane goes to the scalar path, so near the cage the result is the scalar path's.
///
/// Throws std::invalid_argument (check_face_indices, "cage face 3: face index 8 out of range
/// (0..7)") when a face index is out of range, checked once per call.
GreenCoordinates green_coordinates(const MatrixX3d& P, const Mesh& cage, unsigned threads = 0);

/// The same, with the kernel and the threads chosen in `options`: P #P by 3, cage as above;
/// returns phi #P by #C and psi #P by #F. Throws as above.
GreenCoordinates green_coordinates(const MatrixX3d& P, const Mesh& cage, const GreenOptions& options);

/// The same coordinates computed literally as the paper's Algorithm 1 (GCTriInt and the
/// 3x3 solve through the normals N_l), one point and one triangle at a time on the calling thread:
/// the baseline for tests and benchmarks. Slower, and it loses digits for points near a face's
/// plane (the paper skips a triangle whose |w| is below ε, here 1e-12 of the cage diagonal, which
/// loses the whole face's term for a point that close to a face; degenerate sub-triangles, the
/// projected point on a face's edge line or vertex, contribute 0 here). Same contract otherwise:
/// P #P by 3, cage as above; returns phi #P by #C and psi #P by #F; throws as above.
GreenCoordinates green_coordinates_reference(const MatrixX3d& P, const Mesh& cage);

/// Per-face stretch factors of the paper's §4 for a deformation of the cage.
///   rest_cage        rest_cage.V #C by 3, rest_cage.F #F by 3
///   deformed_cage_V  #C by 3 deformed vertex positions (rest_cage's faces)
/// Returns s, an #F vector: with u = v_2 - v_1, v = v_3 - v_1 on the rest face and u', v' on the
/// deformed one,
///     s = sqrt(|u'|² |v|² - 2 (u'·v')(u·v) + |v'|² |u|²) / (sqrt(8) area(t)),
/// 1 for a rigid motion, k for a uniform scale by k. 0 for a zero-area rest face.
/// Throws std::invalid_argument when a face index is out of range (check_face_indices) or
/// deformed_cage_V does not have #C rows ("green_stretch_factors: deformed cage has 7 vertices,
/// the rest cage 8").
Eigen::VectorXd green_stretch_factors(const Mesh& rest_cage, const MatrixX3d& deformed_cage_V);

/// The deformed points of a Green coordinates deformation.
///   g                phi #P by #C and psi #P by #F, as green_coordinates gives them for rest_cage
///   rest_cage        rest_cage.V #C by 3, rest_cage.F #F by 3
///   deformed_cage_V  C', #C by 3 deformed vertex positions (rest_cage's faces)
/// Returns V, #P by 3: V = phi * C' + psi * (s ⊙ N(C')), N(C') the deformed cage's outward unit
/// face normals (#F by 3), s the stretch factors above. With C' = rest_cage.V it reproduces the
/// points g was computed for.
/// Throws std::invalid_argument, all checked before anything is computed, when the sizes of g do
/// not match rest_cage ("green_deform: green coordinates are 1 by 8 and 1 by 12, the cage has 12
/// vertices and 20 faces"), when a face index is out of range (check_face_indices), or when
/// deformed_cage_V does not have #C rows ("green_deform: deformed cage has 7 vertices, the rest
/// cage 8").
MatrixX3d green_deform(const GreenCoordinates& g, const Mesh& rest_cage, const MatrixX3d& deformed_cage_V);

/// The face part of the deformation.
///   rest_cage        rest_cage.V #C by 3, rest_cage.F #F by 3
///   deformed_cage_V  C', #C by 3 deformed vertex positions (rest_cage's faces)
/// Returns s_j N_j(C') for every cage face, #F by 3, so that V = phi C' + psi *
/// green_face_terms(rest_cage, C'). Throws as green_stretch_factors does (the function named
/// "green_face_terms"); the checks cost O(#F) per call, like the terms themselves.
MatrixX3d green_face_terms(const Mesh& rest_cage, const MatrixX3d& deformed_cage_V);

}  // namespace semcage
