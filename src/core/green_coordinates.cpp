// Green coordinates for closed triangle cages.
// Y. Lipman, D. Levin, D. Cohen-Or, "Green Coordinates", ACM Transactions on Graphics 27(3)
// (SIGGRAPH 2008): §3 (Green's third identity), §4 (3D closed form, Algorithm 1, stretch factors).
//
// With η at the origin (a_k = v_k - η for the corners of a cage triangle t with outward unit
// normal n and area A), Green's third identity for u(ξ) = ξ gives, per triangle,
//     φ_k(t) = 1/(4π) ∫_t Γ_k(ξ) (n·ξ)/|ξ|³ dσ      (the double layer, Γ_k t's barycentric functions)
//     ψ(t)   = 1/(4π) ∫_t 1/|ξ| dσ                   (the single layer)
// and φ_i = Σ_{t ∋ v_i} φ_{k(i)}(t). Both are evaluated here in a closed form built from
//   - the signed solid angle Ω of t seen from η (Van Oosterom & Strackee 1983), taken from
//     atan2(2A h, r_0 r_1 r_2 + (a_0·a_1) r_2 + (a_0·a_2) r_1 + (a_1·a_2) r_0), h = n·a_0 the
//     height of η under t's plane (positive on the inner side), r_k = |a_k|;
//   - per edge e = (a, b) of t, unit direction ê, length l: L_e = ∫_e ds/|ξ| = ln((R_b + s_b) /
//     (R_a + s_a)), s = ê·a the position along the edge's line; and the edge's in-plane outward
//     normal m_e = ê × n with d_e = m_e·a, the signed in-plane distance of η's foot p to the edge.
// Writing Γ_k(ξ) = Γ_k(p) + g_k·(ξ - p) and using x/(h² + |x|²)^{3/2} = -∇_x (h² + |x|²)^{-1/2}
// in t's plane (Stokes on the triangle) and div[x (R - |h|)/|x|²] = 1/R:
//     4π φ_k(t) = Γ_k(p) Ω - h Σ_e (g_k·m_e) L_e,     Γ_k(p) = d_{e_k} l_{e_k} / (2A),
//     4π ψ(t)   = Σ_e d_e L_e - |h| |Ω|,              g_k·m_e = -(l_{e_k} / (2A)) m_{e_k}·m_e,
// e_k the edge opposite corner k. These are the paper's integrals (its Algorithm 1 computes the same
// ones by splitting t around p and the cone over t into sub-triangles, GCTriInt); the form here
// differs for robustness and speed:
//   - nothing is divided by a quantity that vanishes as η approaches t's plane. Algorithm 1 solves
//     the 3x3 system [a_0 a_1 a_2] φ(t) = w through (N_{l+1}·w)/(N_{l+1}·a_l), whose denominator is
//     the triple product 2A h / |a_{l+1} × a_{l+2}| and goes to 0 with h (the paper skips the
//     triangle when |w| is small, which is wrong when η's foot lies inside t: the limit of φ(t)
//     there is Γ(p)/2, not 0). Here h multiplies bounded or logarithmic terms only, Ω tends to ±2π
//     or 0 as it should, and a point within kOnFace of the plane is put on its inner side (h = +0,
//     so Ω = 2π over t and the point takes the limit from inside);
//   - the logarithms are formed without cancellation: R + s is computed as ρ²/(R - s) when s < 0
//     (ρ the distance to the edge's line, from a cross product) and the ratio as 1 + δ with
//     log1p, choosing the end of the edge for which nothing cancels;
//   - L_e and r_k depend on the edge or vertex only, so they are computed once per point and
//     shared by the triangles around them: per (point, triangle) there is one atan2, no other
//     transcendental, and a few dot products.
// Σ_k φ_k(t) = Ω/(4π) exactly (Σ Γ_k = 1, Σ g_k = 0), so φ rows sum to Σ_t Ω_t / (4π) = 1 inside.
//
// Two implementations of that form: the scalar path (point_coordinates, one point at a time,
// GreenKernel::reference) and the blocked kernels (green_coordinates_kernel.inc, compiled once
// per instruction set and chosen at run time), which take a SIMD register of points through the
// cage's vertices, edges and triangles with the same formulas in branch-free form, and hand the
// rare points near the cage (see kNearVertex) to the scalar path. A point on a cage edge or
// vertex, where two face planes meet and the form has no limit of its own, is evaluated a hair
// inside the cage (repair_boundary_points).
#include "semcage/core/green_coordinates.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "semcage/core/memory.h"
#include "core/parallel.h"
#include "core/simd_lanes.h"

namespace semcage {
namespace {

constexpr double kFourPi = 4.0 * std::numbers::pi;

// A point closer than this (times the cage's bounding box diagonal) to a triangle's plane counts
// as lying in it, on the inner side. Only a tie-break for h = ±0 and the rounding of h itself
// (a few ulps of the diagonal): the snapped triangle's Ω is then that of the foot while its
// neighbours see the point, an inconsistency of about the snapped height over the triangle's size
// in the row sum (measured 4e-12 with 1e-12, so kept at rounding level).
constexpr double kOnFace = 1e-14;

// The blocked kernels hand a point to the scalar path when it is within kNearVertex (times the
// diagonal) of a cage vertex (closer, the two paths' roundings differ by up to a few 1e-12 of
// the row's largest weight), within 4 kOnFace of a triangle's plane (where they could snap
// differently), or when, for some triangle, |2A h| + |den| of its solid angle's atan2 is below
// kNearEdge r_0 r_1 r_2 (the point near the triangle's boundary, where both arguments are small
// and their rounding is amplified by about 1 / kNearEdge); also when any of its values is not
// finite. So near the cage the kernels give the scalar path's result.
constexpr double kNearVertex = 1e-4;
constexpr double kNearEdge = 1e-3;

struct EdgeRecord {
  int a, b;             ///< cage vertices, a to b
  Eigen::Vector3d dir;  ///< unit direction
  double length;
};

struct FaceRecord {
  int v[3];                ///< cage vertices
  int edge[3];             ///< edge opposite corner k (from v[k+1] to v[k+2], either direction)
  bool degenerate;         ///< zero area: contributes nothing
  Eigen::Vector3d normal;  ///< outward unit normal
  double twice_area;
  Eigen::Vector3d m[3];  ///< in-plane outward normal of edge k
  double edge_length[3];
  double gamma[3];  ///< edge_length / twice_area: Γ_k(p) = d_k gamma_k
  double G[3][3];   ///< g_k · m_e
};

struct Setup {
  std::vector<EdgeRecord> edges;
  std::vector<FaceRecord> faces;
  double on_face = 0.0;
  double on_surface = 0.0;  ///< a point this close to a triangle's plane may lie on it (edges, corners)
  double diagonal = 0.0;
  // For the blocked kernels.
  const Mesh* cage = nullptr;
  std::vector<double> vx, vy, vz;  ///< the cage's vertices, structure of arrays
  double near_vertex = 0.0;        ///< a point this close to a cage vertex takes the scalar path
  double inv_diag3 = 1.0;          ///< 1 / diag³: scales the solid angle's atan2 arguments to about 1
};

Setup make_setup(const Mesh& cage) {
  Setup s;
  const double diag = bounding_box_diagonal(cage.V);
  s.on_face = kOnFace * diag;
  s.on_surface = 1e-9 * diag;
  s.diagonal = diag;
  s.cage = &cage;
  s.near_vertex = kNearVertex * diag;
  s.inv_diag3 = diag > 0.0 ? 1.0 / (diag * diag * diag) : 1.0;
  const auto nc = static_cast<std::size_t>(cage.num_vertices());
  s.vx.resize(nc), s.vy.resize(nc), s.vz.resize(nc);
  for (std::size_t j = 0; j < nc; ++j) {
    s.vx[j] = cage.V(static_cast<Eigen::Index>(j), 0);
    s.vy[j] = cage.V(static_cast<Eigen::Index>(j), 1);
    s.vz[j] = cage.V(static_cast<Eigen::Index>(j), 2);
  }
  const Eigen::Index nf = cage.num_faces();
  std::unordered_map<std::uint64_t, int> edge_id;
  edge_id.reserve(static_cast<std::size_t>(3 * nf));
  s.faces.resize(static_cast<std::size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    FaceRecord& r = s.faces[static_cast<std::size_t>(f)];
    for (int k = 0; k < 3; ++k) r.v[k] = cage.F(f, k);
    const Eigen::Vector3d p[3] = {cage.V.row(r.v[0]).transpose(), cage.V.row(r.v[1]).transpose(),
                                  cage.V.row(r.v[2]).transpose()};
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    r.twice_area = cross.norm();
    r.degenerate = !(r.twice_area > 0.0);
    r.normal = r.degenerate ? Eigen::Vector3d::Zero() : Eigen::Vector3d(cross / r.twice_area);
    for (int k = 0; k < 3; ++k) {
      const int a = r.v[(k + 1) % 3], b = r.v[(k + 2) % 3];
      const auto lo = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b)));
      const auto hi = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::max(a, b)));
      const auto [it, inserted] = edge_id.try_emplace(lo << 32 | hi, static_cast<int>(s.edges.size()));
      if (inserted) {
        EdgeRecord e;
        e.a = a, e.b = b;
        const Eigen::Vector3d d = cage.V.row(b).transpose() - cage.V.row(a).transpose();
        e.length = d.norm();
        e.dir = e.length > 0.0 ? Eigen::Vector3d(d / e.length) : Eigen::Vector3d::Zero();
        s.edges.push_back(e);
      }
      r.edge[k] = it->second;
      const Eigen::Vector3d d = p[(k + 2) % 3] - p[(k + 1) % 3];
      r.edge_length[k] = d.norm();
      r.m[k] = r.degenerate || r.edge_length[k] == 0.0 ? Eigen::Vector3d::Zero()
                                                       : Eigen::Vector3d((d / r.edge_length[k]).cross(r.normal));
    }
    for (int k = 0; k < 3; ++k) {
      r.gamma[k] = r.degenerate ? 0.0 : r.edge_length[k] / r.twice_area;
      for (int e = 0; e < 3; ++e)
        r.G[k][e] = r.degenerate ? 0.0 : -(r.edge_length[k] / r.twice_area) * r.m[k].dot(r.m[e]);
    }
  }
  return s;
}

// L = ∫ ds / |ξ| along the segment from a to b (relative to the point), R_a = |a|, R_b = |b|.
// 0 for a point on the segment itself, where every term L multiplies vanishes (d_e = h = 0).
double edge_log(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra, double rb, const EdgeRecord& e) {
  if (!(e.length > 0.0)) return 0.0;
  const double sa = e.dir.dot(a), sb = e.dir.dot(b);
  const double mid = (sa + sb) / (ra + rb);  // (R_b - R_a) / l
  double num, den;
  if (sa + sb >= 0.0) {  // ln((R_b + s_b) / (R_a + s_a)): R + s has no cancellation at b
    num = e.length * (1.0 + mid);
    den = sa >= 0.0 ? ra + sa : a.cross(e.dir).squaredNorm() / (ra - sa);
  } else {  // the same as ln((R_a - s_a) / (R_b - s_b))
    num = e.length * (1.0 - mid);
    den = sb <= 0.0 ? rb - sb : b.cross(e.dir).squaredNorm() / (rb + sb);
  }
  if (!(den > 0.0)) return 0.0;
  const double L = std::log1p(num / den);
  return std::isfinite(L) ? L : 0.0;
}

struct Scratch {
  std::vector<Eigen::Vector3d> a;  ///< #C: cage vertex minus point
  std::vector<double> r;           ///< #C: |a|
  std::vector<double> L;           ///< #E: edge logarithms
  std::vector<double> phi;         ///< #C: 4π φ
  explicit Scratch(const Mesh& cage, const Setup& s)
      : a(static_cast<std::size_t>(cage.num_vertices())), r(a.size()), L(s.edges.size()), phi(a.size()) {}
};

// 4π φ (into scratch.phi) and 4π ψ (into psi, #F) of one point, by the closed form. `inward`
// gets minus the sum of the normals of the `on_triangles` triangles x lies on (within 1e-9 of
// the diagonal), `solid_angle` the sum of all solid angles (4π inside).
void closed_form(const Eigen::Vector3d& x, const Mesh& cage, const Setup& s, Scratch& scratch, double* psi,
                 Eigen::Vector3d& inward, int& on_triangles, double& solid_angle) {
  inward.setZero();
  on_triangles = 0;
  solid_angle = 0.0;
  const std::size_t nc = scratch.a.size();
  for (std::size_t j = 0; j < nc; ++j) {
    scratch.a[j] = cage.V.row(static_cast<Eigen::Index>(j)).transpose() - x;
    scratch.r[j] = scratch.a[j].norm();
    scratch.phi[j] = 0.0;
  }
  for (std::size_t e = 0; e < s.edges.size(); ++e) {
    const EdgeRecord& edge = s.edges[e];
    const auto ia = static_cast<std::size_t>(edge.a), ib = static_cast<std::size_t>(edge.b);
    scratch.L[e] = edge_log(scratch.a[ia], scratch.a[ib], scratch.r[ia], scratch.r[ib], edge);
  }
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const FaceRecord& t = s.faces[f];
    if (t.degenerate) {
      psi[f] = 0.0;
      continue;
    }
    const Eigen::Vector3d& a0 = scratch.a[static_cast<std::size_t>(t.v[0])];
    const Eigen::Vector3d& a1 = scratch.a[static_cast<std::size_t>(t.v[1])];
    const Eigen::Vector3d& a2 = scratch.a[static_cast<std::size_t>(t.v[2])];
    const double r0 = scratch.r[static_cast<std::size_t>(t.v[0])];
    const double r1 = scratch.r[static_cast<std::size_t>(t.v[1])];
    const double r2 = scratch.r[static_cast<std::size_t>(t.v[2])];
    double h = t.normal.dot(a0);
    if (std::abs(h) <= s.on_surface) {  // on the triangle itself (its closure, with a little slack)?
      const double slack = -1e-9 * t.twice_area;
      if (t.normal.dot(a0.cross(a1)) >= slack && t.normal.dot(a1.cross(a2)) >= slack &&
          t.normal.dot(a2.cross(a0)) >= slack) {
        inward -= t.normal;
        ++on_triangles;
      }
    }
    if (std::abs(h) <= s.on_face) h = 0.0;  // +0: the inner side
    // det[a0 a1 a2] = 2A h exactly; from h it keeps its relative accuracy as h -> 0.
    const double den = r0 * r1 * r2 + a0.dot(a1) * r2 + a0.dot(a2) * r1 + a1.dot(a2) * r0;
    const double omega = 2.0 * std::atan2(t.twice_area * h, den);
    solid_angle += omega;
    const Eigen::Vector3d* corner[3] = {&a0, &a1, &a2};
    double d[3], L[3];
    for (int k = 0; k < 3; ++k) {
      d[k] = t.m[k].dot(*corner[(k + 1) % 3]);
      L[k] = scratch.L[static_cast<std::size_t>(t.edge[k])];
    }
    psi[f] = d[0] * L[0] + d[1] * L[1] + d[2] * L[2] - std::abs(h) * std::abs(omega);
    for (int k = 0; k < 3; ++k) {
      const double gamma = d[k] * t.edge_length[k] / t.twice_area;  // Γ_k(p)
      const double tangential = t.G[k][0] * L[0] + t.G[k][1] * L[1] + t.G[k][2] * L[2];
      scratch.phi[static_cast<std::size_t>(t.v[k])] += gamma * omega - h * tangential;
    }
  }
}

// A point on a cage edge or vertex, where two face planes meet, is where the closed form has no
// limit of its own: h and the solid angle's denominator vanish together and atan2(0, +-0) gives
// 0 or 2π by rounding. Measured on a cube cage: a mesh vertex at a corner came back at 1/8 of its
// place, one on an edge at 1/4 or 1/2, one 1e-12 inside an edge 4e-5 off. It shows in the solid
// angles, which no longer add up to 4π; such a point is evaluated instead a hair inside the cage
// (kBoundaryNudge of the diagonal, along the inward normals of the triangles it lies on): the
// coordinates of a point that close, which reproduce it to that distance and deform continuously.
// Every path comes here for such points (the kernels hand points near the cage to this one).
constexpr double kBoundaryNudge = 1e-7;
void point_coordinates(const Eigen::Vector3d& x, const Mesh& cage, const Setup& s, Scratch& scratch, double* psi) {
  Eigen::Vector3d inward;
  int on_triangles = 0;
  double solid_angle = 0.0;
  closed_form(x, cage, s, scratch, psi, inward, on_triangles, solid_angle);
  // On one triangle only (its inside, or just outside it) the form is right as it is.
  if (on_triangles < 2 || !(inward.norm() > 0.0) || std::abs(solid_angle - kFourPi) <= 1e-9 * kFourPi) return;
  Eigen::Vector3d ignored;
  closed_form(x + kBoundaryNudge * s.diagonal * inward.normalized(), cage, s, scratch, psi, ignored, on_triangles,
              solid_angle);
}

// ------------------------------------------------------------------------------------------------
// The blocked kernels: a block of kLanes points taken through the cage's vertices (a_j, r_j),
// edges (a_a · a_b, L_e) and triangles (Ω, ψ, the corners' φ) with branch-free SIMD arithmetic,
// the per-point data laid out [item][component][lane], so that a block's coordinates are
// contiguous in each column of the column-major phi and psi. One division per edge (in L's
// logarithm) and one per triangle (in Ω's arctangent), no other transcendental.

// Scratch of one thread for the kernels, 64-byte aligned, allocated once per call.
struct AlignedFree {
  void operator()(double* p) const { ::operator delete[](p, std::align_val_t{64}); }
};
using Buffer = std::unique_ptr<double[], AlignedFree>;
Buffer make_buffer(std::size_t n) {
  return Buffer(static_cast<double*>(::operator new[]((n == 0 ? 1 : n) * sizeof(double), std::align_val_t{64})));
}

struct KernelScratch {
  Buffer vertex, edge, acc, lane;
  Scratch scalar;           ///< for the points on the scalar path
  std::vector<double> psi;  ///< #F, likewise
  KernelScratch(const Mesh& cage, const Setup& s, int lanes)
      : vertex(make_buffer(4 * static_cast<std::size_t>(lanes) * s.vx.size())),
        edge(make_buffer(2 * static_cast<std::size_t>(lanes) * s.edges.size())),
        acc(make_buffer(static_cast<std::size_t>(lanes) * s.vx.size())),
        lane(make_buffer(4 * static_cast<std::size_t>(lanes))),
        scalar(cage, s),
        psi(s.faces.size()) {}
};

// The lanes in `reference` of the block at row i, recomputed on the scalar path.
void reference_lanes(const Setup& s, KernelScratch& scratch, const MatrixX3d& P, GreenCoordinates& g, std::ptrdiff_t i,
                     unsigned reference) {
  for (; reference != 0; reference &= reference - 1) {
    const Eigen::Index row = static_cast<Eigen::Index>(i + std::countr_zero(reference));
    point_coordinates(P.row(row).transpose(), *s.cage, s, scratch.scalar, scratch.psi.data());
    for (Eigen::Index j = 0; j < g.phi.cols(); ++j)
      g.phi(row, j) = scratch.scalar.phi[static_cast<std::size_t>(j)] / kFourPi;
    for (Eigen::Index f = 0; f < g.psi.cols(); ++f) g.psi(row, f) = scratch.psi[static_cast<std::size_t>(f)] / kFourPi;
  }
}

using RangeKernel = void (*)(const Setup&, KernelScratch&, const MatrixX3d&, GreenCoordinates&, std::ptrdiff_t,
                             std::ptrdiff_t);

// fdlibm's logarithm (e_log.c): R(z) = Lg1 z + ... + Lg7 z^7 with 2 atanh(s) = 2s + s R(s^2) for
// |s| <= 3 - 2 sqrt 2; ln 2 split so that k ln2_hi is exact.
constexpr double kLg[7] = {6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01,
                           2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01,
                           1.479819860511658591e-01};
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;
constexpr double kSqrt2 = 1.41421356237309504880;

// The kernel once per instruction set (namespaces portable, avx2, avx512, with Cephes' arctangent
// constants), cpu_has and kernel_for: see simd_lanes.h.
#define SEMCAGE_SIMD_KERNEL_INC "core/green_coordinates_kernel.inc"
#include "core/simd_lanes.h"
#undef SEMCAGE_SIMD_KERNEL_INC

// ------------------------------------------------------------------------------------------------
// The paper's Algorithm 1, as written there, for green_coordinates_reference.

// GCTriInt(p, v1, v2, η): -1/(4π) times the integral of 1/|ξ - η| over the triangle (p, v1, v2),
// where p is the foot of η on the triangle's plane (or η itself). The integrand is radial about p;
// in polar coordinates about p the ray at angle θ to the line v1 v2 meets it at distance
// sqrt(λ)/sin θ, λ the squared distance from p to that line, c = |p - η|².
double gc_tri_int(const Eigen::Vector3d& p, const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                  const Eigen::Vector3d& eta) {
  const Eigen::Vector3d e = v2 - v1, f = p - v1, g1 = v1 - p, g2 = v2 - p;
  const double ne = e.norm(), nf = f.norm(), ng2 = g2.norm();
  if (ne == 0.0 || nf == 0.0 || ng2 == 0.0) return 0.0;  // degenerate sub-triangle
  const double alpha = std::acos(std::clamp(e.dot(f) / (ne * nf), -1.0, 1.0));
  const double beta = std::acos(std::clamp(g1.dot(g2) / (nf * ng2), -1.0, 1.0));
  // λ = |f|² sin² α, from the cross product: acos loses half the digits near 0, which would
  // leave a p on the line v1 v2 with λ ~ 1e-16 |f|² instead of 0.
  const double lambda = e.cross(f).squaredNorm() / (ne * ne);
  // p on (or within rounding of) the line v1 v2: a zero-area sub-triangle, where the formula
  // below is 0 * log(0) or 0 / 0.
  if (!(lambda > 1e-24 * ne * ne)) return 0.0;
  const double c = (p - eta).squaredNorm();
  const double sqrt_c = std::sqrt(c), sqrt_lambda = std::sqrt(lambda);
  const double thetas[2] = {std::numbers::pi - alpha, std::numbers::pi - alpha - beta};
  double I[2];
  for (int i = 0; i < 2; ++i) {
    const double S = std::sin(thetas[i]), C = std::cos(thetas[i]);
    const double sign = S > 0.0 ? 1.0 : (S < 0.0 ? -1.0 : 0.0);
    I[i] = -0.5 * sign *
           (2.0 * sqrt_c * std::atan(sqrt_c * C / std::sqrt(lambda + S * S * c)) +
            sqrt_lambda *
                std::log(
                    2.0 * sqrt_lambda * S * S / ((1.0 - C) * (1.0 - C)) *
                    (1.0 - 2.0 * c * C / (c * (1.0 + C) + lambda + std::sqrt(lambda * lambda + lambda * c * S * S)))));
  }
  return -std::abs(I[0] - I[1] - sqrt_c * beta) / kFourPi;
}

// The caller's preconditions of the deformation functions: valid faces, and the deformed cage's vertices (#C by 3)
// those of the rest cage; std::invalid_argument "function: ..." otherwise.
void check_deformed_cage(const char* function, const Mesh& rest_cage, const MatrixX3d& deformed_cage_V) {
  check_face_indices(rest_cage, "cage");
  if (deformed_cage_V.rows() != rest_cage.num_vertices())
    throw std::invalid_argument(std::string(function) + ": deformed cage has " +
                                std::to_string(deformed_cage_V.rows()) + " vertices, the rest cage " +
                                std::to_string(rest_cage.num_vertices()));
}

// green_stretch_factors without the checks.
Eigen::VectorXd stretch_factors(const Mesh& rest_cage, const MatrixX3d& deformed_cage_V) {
  Eigen::VectorXd s(rest_cage.num_faces());
  for (Eigen::Index j = 0; j < rest_cage.num_faces(); ++j) {
    const int i0 = rest_cage.F(j, 0), i1 = rest_cage.F(j, 1), i2 = rest_cage.F(j, 2);
    const Eigen::Vector3d u = rest_cage.V.row(i1) - rest_cage.V.row(i0), v = rest_cage.V.row(i2) - rest_cage.V.row(i0);
    const Eigen::Vector3d u2 = deformed_cage_V.row(i1) - deformed_cage_V.row(i0),
                          v2 = deformed_cage_V.row(i2) - deformed_cage_V.row(i0);
    const double area = 0.5 * u.cross(v).norm();
    const double q =
        u2.squaredNorm() * v.squaredNorm() - 2.0 * u2.dot(v2) * u.dot(v) + v2.squaredNorm() * u.squaredNorm();
    s(j) = area > 0.0 ? std::sqrt(std::max(q, 0.0)) / (std::sqrt(8.0) * area) : 0.0;
  }
  return s;
}

// green_face_terms without the checks.
MatrixX3d face_terms(const Mesh& rest_cage, const MatrixX3d& deformed_cage_V) {
  const Eigen::VectorXd s = stretch_factors(rest_cage, deformed_cage_V);
  MatrixX3d sN(rest_cage.num_faces(), 3);
  for (Eigen::Index j = 0; j < rest_cage.num_faces(); ++j) {
    const Eigen::Vector3d a = deformed_cage_V.row(rest_cage.F(j, 0)), b = deformed_cage_V.row(rest_cage.F(j, 1)),
                          c = deformed_cage_V.row(rest_cage.F(j, 2));
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double norm = cross.norm();
    sN.row(j) = norm > 0.0 ? Eigen::RowVector3d(s(j) * cross.transpose() / norm) : Eigen::RowVector3d::Zero();
  }
  return sN;
}

}  // namespace

bool green_kernel_available(GreenKernel kernel) { return cpu_has(kernel); }

GreenKernel green_best_kernel() {
  static const GreenKernel best = cpu_has(GreenKernel::avx512) ? GreenKernel::avx512
                                  : cpu_has(GreenKernel::avx2) ? GreenKernel::avx2
                                                               : GreenKernel::portable;
  return best;
}

const char* green_kernel_name(GreenKernel kernel) {
  switch (kernel) {
    case GreenKernel::automatic:
      return "automatic";
    case GreenKernel::reference:
      return "reference";
    case GreenKernel::portable:
      return "portable";
    case GreenKernel::avx2:
      return "avx2";
    case GreenKernel::avx512:
      return "avx512";
  }
  return "unknown";
}

GreenCoordinates green_coordinates(const MatrixX3d& P, const Mesh& cage, unsigned threads) {
  GreenOptions options;
  options.threads = threads;
  return green_coordinates(P, cage, options);
}

GreenCoordinates green_coordinates(const MatrixX3d& P, const Mesh& cage, const GreenOptions& options) {
  check_face_indices(cage, "cage");
  const Eigen::Index np = P.rows(), nc = cage.num_vertices(), nf = cage.num_faces();
  GreenCoordinates g;
  if (np == 0 || nf == 0) {
    g.phi.setZero(np, nc);
    g.psi.setZero(np, nf);
    return g;
  }
  const Setup setup = make_setup(cage);
  GreenKernel kernel = options.kernel;
  if (kernel == GreenKernel::automatic || !cpu_has(kernel)) kernel = green_best_kernel();
  if (kernel == GreenKernel::reference) {
    g.phi.setZero(np, nc);
    g.psi.setZero(np, nf);
    // A thread only for at least 2^16 point-triangle pairs: below that, starting one costs more.
    const std::ptrdiff_t min_points = std::max<std::ptrdiff_t>(1, (std::ptrdiff_t{1} << 16) / nf);
    parallel_for_blocks(
        np,
        [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
          Scratch scratch(cage, setup);
          std::vector<double> psi(static_cast<std::size_t>(nf));
          for (std::ptrdiff_t i = begin; i < end; ++i) {
            point_coordinates(P.row(i).transpose(), cage, setup, scratch, psi.data());
            for (Eigen::Index j = 0; j < nc; ++j) g.phi(i, j) = scratch.phi[static_cast<std::size_t>(j)] / kFourPi;
            for (Eigen::Index f = 0; f < nf; ++f) g.psi(i, f) = psi[static_cast<std::size_t>(f)] / kFourPi;
          }
        },
        options.threads, min_points);
    return g;
  }
  // The kernels write every entry: no zeroing pass, and huge pages asked for where large.
  g.phi.resize(np, nc);
  g.psi.resize(np, nf);
  advise_huge_pages(g.phi.data(), static_cast<std::size_t>(g.phi.size()) * sizeof(double));
  advise_huge_pages(g.psi.data(), static_cast<std::size_t>(g.psi.size()) * sizeof(double));
  const KernelChoice choice = kernel_for(kernel);
  // A thread only for at least 2^18 point-triangle pairs (about a millisecond in the kernels).
  const std::ptrdiff_t min_points = std::max<std::ptrdiff_t>(16, (std::ptrdiff_t{1} << 18) / nf);
  parallel_for_blocks(
      np,
      [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
        KernelScratch scratch(cage, setup, choice.lanes);
        choice.run(setup, scratch, P, g, begin, end);
      },
      options.threads, min_points);
  return g;
}

GreenCoordinates green_coordinates_reference(const MatrixX3d& P, const Mesh& cage) {
  check_face_indices(cage, "cage");
  const Eigen::Index np = P.rows(), nc = cage.num_vertices(), nf = cage.num_faces();
  GreenCoordinates g;
  g.phi.setZero(np, nc);
  g.psi.setZero(np, nf);
  const double epsilon = 1e-12 * bounding_box_diagonal(cage.V);
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < np; ++i) {
    const Eigen::Vector3d eta = P.row(i).transpose();
    for (Eigen::Index j = 0; j < nf; ++j) {
      Eigen::Vector3d v[3];
      for (int l = 0; l < 3; ++l) v[l] = cage.V.row(cage.F(j, l)).transpose() - eta;
      const Eigen::Vector3d cross = (v[1] - v[0]).cross(v[2] - v[0]);
      if (!(cross.norm() > 0.0)) continue;
      const Eigen::Vector3d n = cross.normalized();
      const Eigen::Vector3d p = v[0].dot(n) * n;
      double s[3], I[3], II[3];
      Eigen::Vector3d N[3];
      for (int l = 0; l < 3; ++l) {
        const Eigen::Vector3d& a = v[l];
        const Eigen::Vector3d& b = v[(l + 1) % 3];
        const double side = (a - p).cross(b - p).dot(n);
        s[l] = side > 0.0 ? 1.0 : (side < 0.0 ? -1.0 : 0.0);
        I[l] = gc_tri_int(p, a, b, origin);
        II[l] = gc_tri_int(origin, b, a, origin);
        const Eigen::Vector3d q = b.cross(a);
        const double nq = q.norm();
        N[l] = nq > 0.0 ? Eigen::Vector3d(q / nq) : Eigen::Vector3d::Zero();
      }
      const double face_integral = -std::abs(s[0] * I[0] + s[1] * I[1] + s[2] * I[2]);
      g.psi(i, j) = -face_integral;
      const Eigen::Vector3d w = n * face_integral + N[0] * II[0] + N[1] * II[1] + N[2] * II[2];
      if (w.norm() > epsilon)
        for (int l = 0; l < 3; ++l) {
          const Eigen::Vector3d& Nl = N[(l + 1) % 3];
          g.phi(i, cage.F(j, l)) += Nl.dot(w) / Nl.dot(v[l]);
        }
    }
  }
  return g;
}

Eigen::VectorXd green_stretch_factors(const Mesh& rest_cage, const MatrixX3d& deformed_cage_V) {
  check_deformed_cage("green_stretch_factors", rest_cage, deformed_cage_V);
  return stretch_factors(rest_cage, deformed_cage_V);
}

MatrixX3d green_deform(const GreenCoordinates& g, const Mesh& rest_cage, const MatrixX3d& deformed_cage_V) {
  if (g.phi.cols() != rest_cage.num_vertices() || g.psi.cols() != rest_cage.num_faces() || g.phi.rows() != g.psi.rows())
    throw std::invalid_argument(
        "green_deform: green coordinates are " + std::to_string(g.phi.rows()) + " by " + std::to_string(g.phi.cols()) +
        " and " + std::to_string(g.psi.rows()) + " by " + std::to_string(g.psi.cols()) + ", the cage has " +
        std::to_string(rest_cage.num_vertices()) + " vertices and " + std::to_string(rest_cage.num_faces()) + " faces");
  check_deformed_cage("green_deform", rest_cage, deformed_cage_V);
  MatrixX3d V = g.phi * deformed_cage_V;
  V.noalias() += g.psi * face_terms(rest_cage, deformed_cage_V);
  return V;
}

MatrixX3d green_face_terms(const Mesh& rest_cage, const MatrixX3d& deformed_cage_V) {
  check_deformed_cage("green_face_terms", rest_cage, deformed_cage_V);
  return face_terms(rest_cage, deformed_cage_V);
}

}  // namespace semcage
