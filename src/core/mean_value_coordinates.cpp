// Mean value coordinates for closed triangle meshes.
// T. Ju, S. Schaefer, J. Warren, "Mean value coordinates for closed triangular meshes",
// ACM Transactions on Graphics 24(3) (SIGGRAPH 2005), §3.2 and the pseudo-code of Figure 4.
//
// Two implementations of the same coordinates.
//
// The robust scalar path, mean_value_coordinates_point, follows Figure 4 with these departures,
// all for robustness:
// - angles between unit vectors are 2·atan2(|a-b|, |a+b|) instead of 2·asin(|a-b|/2), which loses
//   half the digits near pi (the case that decides whether the point lies on a face);
// - c_i is clamped to [-1, 1] before sqrt(1 - c_i^2);
// - a triangle whose spherical projection is degenerate (the point in its plane, outside it) is
//   skipped, as in the paper, but tested on sin(theta) too so no division by zero can occur;
// - the final sum is checked; a non-normalisable point falls back to its nearest cage vertex.
//
// The blocked kernels (mean_value_coordinates_kernel.inc, compiled once per instruction set and
// chosen at run time) use the vector form of §3.2 instead: the projection of triangle T onto the
// unit sphere around x has the mean vector m = ½ Σ_k θ_k n_k, n_k the unit normal of the plane
// through x and the edge opposite corner k, θ_k that edge's arc; T's coordinates are
// λ = [u_0 u_1 u_2]^{-1} m, i.e. λ_k = (c_k · m) / det[u_0 u_1 u_2] with c_k = u_{k+1} × u_{k+2},
// and w_{i_k} += 2 λ_k / d_k (the factor 2 gives the scalar path's scale, so that terms of both
// can be summed). Mathematically this is the same sum as Figure 4 (c_i and s_i there are
// the cosine and sine of the spherical triangle's angles), but it needs one arctangent per cage
// edge, shared by the edge's two triangles, and no sine. A block of points (one SIMD register of
// them) is taken through the cage's vertices, edges and triangles, so every inner loop is
// straight-line vector code. Where that form loses digits -- the point near the triangle's plane,
// near an edge, or a denominator the scalar path would test -- the (point, triangle) pair is
// flagged and handed to the scalar path's per-triangle code, which either adds the same term the
// scalar path would or finds the point on the cage and recomputes the whole point there (the
// thresholds: kSliver below). For large W it also asks for transparent huge pages (see
// advise_huge_pages).
#include "semcage/core/mean_value_coordinates.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <new>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "semcage/core/memory.h"
#include "core/parallel.h"
#include "core/simd_lanes.h"

namespace semcage {
namespace {

double angle_between_unit(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return 2.0 * std::atan2((a - b).norm(), (a + b).norm());
}

// What one triangle does to one point on the scalar path.
struct FaceTerm {
  enum Kind { add, skip, on_face } kind = skip;
  double w[3] = {0.0, 0.0, 0.0};  ///< add: the terms of the three corners; on_face: barycentric
};

// The scalar path's treatment of one triangle (corners p, unit vectors u towards them, distances
// d), shared by mean_value_coordinates_point and the kernels' fallback so that both compute the
// same term with the same operations.
FaceTerm reference_face_term(const Eigen::Vector3d& x, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                             const Eigen::Vector3d& p2, const Eigen::Vector3d& u0, const Eigen::Vector3d& u1,
                             const Eigen::Vector3d& u2, const double d[3], double snap, double epsilon) {
  FaceTerm term;
  // On (or within `snap` of) this triangle: its linear interpolant, the limit of MVC there.
  // Tested on the plane distance rather than on the angle sum, which only falls below pi
  // quadratically in the distance and so cannot see points closer than ~1e-8.
  const Eigen::Vector3d normal = (p1 - p0).cross(p2 - p0);
  const double twice_area = normal.norm();
  if (twice_area > 0.0) {
    const double height = normal.dot(x - p0) / twice_area;
    if (std::abs(height) <= snap) {
      const Eigen::Vector3d q = x - height * normal / twice_area;
      const double b0 = (p1 - q).cross(p2 - q).dot(normal) / (twice_area * twice_area);
      const double b1 = (p2 - q).cross(p0 - q).dot(normal) / (twice_area * twice_area);
      const double b2 = 1.0 - b0 - b1;
      const double tol = -snap / std::sqrt(twice_area);
      if (b0 >= tol && b1 >= tol && b2 >= tol) {
        term.kind = FaceTerm::on_face;
        term.w[0] = b0, term.w[1] = b1, term.w[2] = b2;
        return term;
      }
    }
  }
  // theta[k] is the angle opposite corner k, between the other two unit vectors.
  const double theta[3] = {angle_between_unit(u1, u2), angle_between_unit(u2, u0), angle_between_unit(u0, u1)};
  const double h = 0.5 * (theta[0] + theta[1] + theta[2]);
  const double sin_theta[3] = {std::sin(theta[0]), std::sin(theta[1]), std::sin(theta[2])};
  // sin(phi_k) = det[u0 u1 u2] / (sin theta_{k+1} sin theta_{k-1}) (spherical law of sines);
  // computed from the determinant, not as sqrt(1 - c^2), which has no digits left when x is
  // near the triangle's plane.
  const double det = u0.dot(u1.cross(u2));
  double c[3], s[3];
  for (int k = 0; k < 3; ++k) {
    const double denom = sin_theta[(k + 1) % 3] * sin_theta[(k + 2) % 3];
    if (denom <= epsilon) return term;  // x in the triangle's plane, outside it: no contribution
    c[k] = std::clamp(2.0 * std::sin(h) * std::sin(h - theta[k]) / denom - 1.0, -1.0, 1.0);
    s[k] = std::clamp(det / denom, -1.0, 1.0);
    if (std::abs(s[k]) <= epsilon) return term;
  }
  term.kind = FaceTerm::add;
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    term.w[k] = (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) / (d[k] * sin_theta[k1] * s[k2]);
  }
  return term;
}

// d_j and u_j exactly as the scalar path computes them.
double vertex_distance(const Mesh& cage, Eigen::Index j, const Eigen::Vector3d& x) {
  const Eigen::Vector3d v = cage.V.row(j).transpose() - x;
  return v.norm();
}
Eigen::Vector3d vertex_direction(const Mesh& cage, Eigen::Index j, const Eigen::Vector3d& x, double d) {
  return (cage.V.row(j).transpose() - x) / d;
}

// mean_value_coordinates_point without the check of the cage's faces, for the paths that check them once per call.
bool point_weights(const Eigen::Vector3d& x, const Mesh& cage, double snap, double epsilon, double* w,
                   Eigen::Vector3d* u, double* d) {
  const Eigen::Index nc = cage.num_vertices();

  Eigen::Index nearest = 0;
  for (Eigen::Index j = 0; j < nc; ++j) {
    d[j] = vertex_distance(cage, j, x);
    if (d[j] < d[nearest]) nearest = j;
  }
  std::fill(w, w + nc, 0.0);
  if (nc == 0) return false;
  if (d[nearest] <= snap) {  // on a cage vertex: Lagrange property
    w[nearest] = 1.0;
    return true;
  }
  for (Eigen::Index j = 0; j < nc; ++j) u[j] = vertex_direction(cage, j, x, d[j]);

  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const int idx[3] = {cage.F(f, 0), cage.F(f, 1), cage.F(f, 2)};
    const double df[3] = {d[idx[0]], d[idx[1]], d[idx[2]]};
    const FaceTerm term =
        reference_face_term(x, cage.V.row(idx[0]).transpose(), cage.V.row(idx[1]).transpose(),
                            cage.V.row(idx[2]).transpose(), u[idx[0]], u[idx[1]], u[idx[2]], df, snap, epsilon);
    if (term.kind == FaceTerm::on_face) {
      std::fill(w, w + nc, 0.0);
      w[idx[0]] = term.w[0], w[idx[1]] = term.w[1], w[idx[2]] = term.w[2];
      return true;
    }
    if (term.kind == FaceTerm::add)
      for (int k = 0; k < 3; ++k) w[idx[k]] += term.w[k];
  }

  double sum = 0.0;
  for (Eigen::Index j = 0; j < nc; ++j) sum += w[j];
  bool finite = std::isfinite(sum) && std::abs(sum) > 0.0;
  if (finite) {
    for (Eigen::Index j = 0; j < nc; ++j) {
      w[j] /= sum;
      finite = finite && std::isfinite(w[j]);
    }
  }
  if (!finite) {
    std::fill(w, w + nc, 0.0);
    w[nearest] = 1.0;
    return false;
  }
  return true;
}

}  // namespace

bool mean_value_coordinates_point(const Eigen::Vector3d& x, const Mesh& cage, double snap, double epsilon, double* w,
                                  Eigen::Vector3d* u, double* d) {
  check_face_indices(cage, "cage");
  return point_weights(x, cage, snap, epsilon, w, u, d);
}

namespace {

// ------------------------------------------------------------------------------------------------
// What the kernels share: the cage in structure-of-arrays form, built once per call.

// One cage triangle as the kernels read it. Corner k has vertex v[k]; the edge opposite it runs
// from v[k+1] to v[k+2] and its per-point data sits in edge slot slot[k], stored for the edge's
// first direction of use; sign[k] = ±1 says whether this triangle runs it the same way.
struct FaceRecord {
  int v[3];
  int slot[3];
  double sign[3];         ///< 2 m = Σ sign[k] (θ_k / |C_k|) C_k
  double lambda_sign[2];  ///< sign[1] sign[0], sign[2] sign[0]: λ_k = lambda_sign (C_k · m) / (C_0 · u_0)
  double normal[3];       ///< unit normal; zero for a zero-area triangle, which is always flagged
  double origin[3];       ///< corner 0
};

struct EdgeRecord {
  int a, b, slot;  ///< C = u_a × u_b goes to slot `slot`
};

// Triangles are taken in chunks: the chunk's new edges first (into slots), then its triangles.
// Slots are recycled once an edge's last triangle is done, so the edge buffer stays small (the
// cage's "front", not all its edges) and in cache.
struct Chunk {
  int face_begin, face_end, edge_begin, edge_end;
};

constexpr int kChunkFaces = 32;

// A (point, triangle) pair takes the scalar path when min_k |sin φ_k| = |det| / max_k(sin θ_{k+1}
// sin θ_{k+2}) < kSliver (the point within about kSliver of the triangle's plane, angularly),
// when one of its edges subtends an arc within asin(kNearEdge) of pi (the point near that edge),
// when a product sin θ sin θ is below twice the scalar path's epsilon (which it would skip), or
// when the point is within the plane margin of the triangle's plane (where the scalar path may
// find it on the triangle). Both forms' rounding error in a triangle's terms grows as sin φ
// falls; with kSliver = 1e-3 the kernels and the scalar path agree to about 5e-14 inside a cage
// and 3e-12 outside it, where the scalar path's own error is larger than that (see the tests).
// 0.05-0.15% of the pairs then take the scalar path, at some 50 times the cost of a pair in the
// kernels; kSliver = 1e-2 cuts the disagreement about six times but sends ten times the pairs.
constexpr double kSliver = 1e-3;
constexpr double kNearEdge = 1e-3;

struct Setup {
  const Mesh* cage = nullptr;
  Eigen::Index nc = 0, nf = 0;
  std::vector<double> vx, vy, vz;
  std::vector<FaceRecord> faces;
  std::vector<EdgeRecord> edges;
  std::vector<Chunk> chunks;
  int slots = 0;
  double snap = 0.0, epsilon = 0.0, diag = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double sliver = kSliver, denominator = 0.0;
};

Setup make_setup(const Mesh& cage, double snap, double epsilon) {
  Setup s;
  s.cage = &cage;
  s.nc = cage.num_vertices();
  s.nf = cage.num_faces();
  s.snap = snap;
  s.epsilon = epsilon;
  s.diag = bounding_box_diagonal(cage.V);
  s.centre = s.nc > 0 ? Eigen::Vector3d(0.5 * (cage.V.colwise().minCoeff() + cage.V.colwise().maxCoeff()).transpose())
                      : Eigen::Vector3d::Zero();
  s.sliver = std::max(kSliver, 2.0 * epsilon);
  s.denominator = 2.0 * epsilon;
  s.vx.resize(static_cast<std::size_t>(s.nc));
  s.vy.resize(static_cast<std::size_t>(s.nc));
  s.vz.resize(static_cast<std::size_t>(s.nc));
  for (Eigen::Index j = 0; j < s.nc; ++j) {
    s.vx[static_cast<std::size_t>(j)] = cage.V(j, 0);
    s.vy[static_cast<std::size_t>(j)] = cage.V(j, 1);
    s.vz[static_cast<std::size_t>(j)] = cage.V(j, 2);
  }

  // Undirected edges, numbered in order of first use, with that use's direction.
  const auto nf = static_cast<std::size_t>(s.nf);
  std::unordered_map<std::uint64_t, int> edge_id;
  edge_id.reserve(3 * nf);
  std::vector<int> face_edge(3 * nf), first_dir_a;
  std::vector<double> face_sign(3 * nf);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = cage.F(static_cast<Eigen::Index>(f), (k + 1) % 3);
      const int b = cage.F(static_cast<Eigen::Index>(f), (k + 2) % 3);
      const auto lo = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b)));
      const auto hi = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::max(a, b)));
      const auto [it, inserted] = edge_id.try_emplace(lo << 32 | hi, static_cast<int>(first_dir_a.size()));
      if (inserted) first_dir_a.push_back(a);
      face_edge[3 * f + static_cast<std::size_t>(k)] = it->second;
      const bool same_way = first_dir_a[static_cast<std::size_t>(it->second)] == a;
      face_sign[3 * f + static_cast<std::size_t>(k)] = same_way ? 1.0 : -1.0;
    }
  const std::size_t ne = first_dir_a.size();

  const std::size_t nchunks = (nf + kChunkFaces - 1) / kChunkFaces;
  std::vector<int> last_chunk(ne, -1);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      last_chunk[static_cast<std::size_t>(face_edge[3 * f + static_cast<std::size_t>(k)])] =
          static_cast<int>(f / kChunkFaces);
  std::vector<std::vector<int>> ending(nchunks);
  for (std::size_t e = 0; e < ne; ++e) ending[static_cast<std::size_t>(last_chunk[e])].push_back(static_cast<int>(e));

  std::vector<int> slot_of(ne, -1), free_slots;
  s.faces.resize(nf);
  s.edges.reserve(ne);
  s.chunks.reserve(nchunks);
  for (std::size_t c = 0; c < nchunks; ++c) {
    Chunk chunk;
    chunk.face_begin = static_cast<int>(c * kChunkFaces);
    chunk.face_end = static_cast<int>(std::min(nf, (c + 1) * kChunkFaces));
    chunk.edge_begin = static_cast<int>(s.edges.size());
    for (int f = chunk.face_begin; f < chunk.face_end; ++f) {
      FaceRecord& r = s.faces[static_cast<std::size_t>(f)];
      for (int k = 0; k < 3; ++k) {
        const auto fk = 3 * static_cast<std::size_t>(f) + static_cast<std::size_t>(k);
        const auto e = static_cast<std::size_t>(face_edge[fk]);
        if (slot_of[e] < 0) {
          if (free_slots.empty()) {
            slot_of[e] = s.slots++;
          } else {
            slot_of[e] = free_slots.back();
            free_slots.pop_back();
          }
          const int a = first_dir_a[e];
          const int fa = cage.F(f, (k + 1) % 3), fb = cage.F(f, (k + 2) % 3);
          s.edges.push_back({a, a == fa ? fb : fa, slot_of[e]});
        }
        r.v[k] = cage.F(f, k);
        r.slot[k] = slot_of[e];
        r.sign[k] = face_sign[fk];
      }
      r.lambda_sign[0] = face_sign[3 * static_cast<std::size_t>(f) + 1] * face_sign[3 * static_cast<std::size_t>(f)];
      r.lambda_sign[1] = face_sign[3 * static_cast<std::size_t>(f) + 2] * face_sign[3 * static_cast<std::size_t>(f)];
      const Eigen::Vector3d p0 = cage.V.row(r.v[0]), p1 = cage.V.row(r.v[1]), p2 = cage.V.row(r.v[2]);
      const Eigen::Vector3d normal = (p1 - p0).cross(p2 - p0);
      const double twice_area = normal.norm();
      const Eigen::Vector3d n = twice_area > 0.0 && std::isfinite(twice_area) ? Eigen::Vector3d(normal / twice_area)
                                                                              : Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) r.normal[k] = n(k), r.origin[k] = p0(k);
    }
    chunk.edge_end = static_cast<int>(s.edges.size());
    s.chunks.push_back(chunk);
    for (int e : ending[c]) free_slots.push_back(slot_of[static_cast<std::size_t>(e)]);
  }
  return s;
}

// 64-byte aligned doubles (one AVX-512 register, one cache line).
class AlignedDoubles {
public:
  explicit AlignedDoubles(std::size_t n)
      : data_(static_cast<double*>(
            ::operator new[](std::max<std::size_t>(n, 1) * sizeof(double), std::align_val_t(64)))) {}
  ~AlignedDoubles() { ::operator delete[](data_, std::align_val_t(64)); }
  AlignedDoubles(const AlignedDoubles&) = delete;
  AlignedDoubles& operator=(const AlignedDoubles&) = delete;
  double* get() const { return data_; }

private:
  double* data_;
};

// One thread's scratch for a kernel with `lanes` points per block; allocated once per call.
struct Scratch {
  Scratch(const Setup& s, int lanes)
      : u(static_cast<std::size_t>(s.nc) * 4 * static_cast<std::size_t>(lanes)),
        e(static_cast<std::size_t>(std::max(s.slots, 1)) * 5 * static_cast<std::size_t>(lanes)),
        w(static_cast<std::size_t>(s.nc) * static_cast<std::size_t>(lanes)),
        lane(8 * static_cast<std::size_t>(lanes)),
        ref_u(static_cast<std::size_t>(s.nc)),
        ref_d(static_cast<std::size_t>(s.nc)),
        ref_w(static_cast<std::size_t>(s.nc)) {
    flagged.reserve(static_cast<std::size_t>(s.nf));
  }
  AlignedDoubles u;     ///< per cage vertex j: u_x, u_y, u_z, 1/d, each `lanes` wide
  AlignedDoubles e;     ///< per edge slot: C_x, C_y, C_z, θ/|C|, |C| (0 near pi), each `lanes` wide
  AlignedDoubles w;     ///< per cage vertex: the unnormalised weights of the block's points
  AlignedDoubles lane;  ///< x, y, z, plane margin, output staging: `lanes` wide each
  std::vector<std::pair<int, unsigned>> flagged;  ///< (triangle, lanes) for the scalar path
  std::vector<Eigen::Vector3d> ref_u;
  std::vector<double> ref_d, ref_w;
};

struct Progress {
  const MvcOptions* options;
  std::atomic<std::int64_t>* done;
  std::thread::id caller;
  std::int64_t total;
  std::int64_t pending = 0;
  void add(std::int64_t n) {
    if (!options->progress) return;
    pending += n;
    if (pending < 256) return;
    const auto now = done->fetch_add(pending) + pending;
    pending = 0;
    if (std::this_thread::get_id() == caller) options->progress(now, total);
  }
};

// Loads the block's points into the lane arrays (padding a short block with its last point) and
// returns the lanes that must take the scalar path outright (non-finite coordinates).
unsigned load_block(const Setup& s, Scratch& scratch, const MatrixX3d& P, std::ptrdiff_t i, int count, int lanes) {
  double* x = scratch.lane.get();
  double* y = x + lanes;
  double* z = y + lanes;
  double* margin = z + lanes;
  unsigned reference = 0;
  for (int l = 0; l < lanes; ++l) {
    const Eigen::Index r = static_cast<Eigen::Index>(i + std::min(l, count - 1));
    Eigen::Vector3d p = P.row(r).transpose();
    if (!p.allFinite()) {
      reference |= 1u << l;
      p = s.centre;  // keeps the lane's arithmetic finite; its result is replaced
    }
    x[l] = p(0), y[l] = p(1), z[l] = p(2);
    // Where the scalar path's plane distance could fall within `snap`: its own and our rounding
    // (a few ulps of |x - corner|) on top of snap itself.
    margin[l] = 2.0 * s.snap + 1e-14 * (s.diag + (p - s.centre).norm());
  }
  return reference;
}

// The flagged (triangle, lane) pairs on the scalar path: their terms are added to the block's
// accumulators; a lane found on a triangle is returned for the scalar path as a whole.
unsigned resolve_flagged(const Setup& s, Scratch& scratch, int lanes, unsigned reference) {
  const Mesh& cage = *s.cage;
  const double* x = scratch.lane.get();
  double* acc = scratch.w.get();
  for (const auto& [f, lane_bits] : scratch.flagged) {
    const FaceRecord& r = s.faces[static_cast<std::size_t>(f)];
    for (unsigned bits = lane_bits & ~reference; bits != 0; bits &= bits - 1) {
      const int l = std::countr_zero(bits);
      if (reference & (1u << l)) continue;
      const Eigen::Vector3d p(x[l], x[lanes + l], x[2 * lanes + l]);
      double d[3];
      Eigen::Vector3d u[3], corner[3];
      for (int k = 0; k < 3; ++k) {
        corner[k] = cage.V.row(r.v[k]).transpose();
        d[k] = vertex_distance(cage, r.v[k], p);
        u[k] = vertex_direction(cage, r.v[k], p, d[k]);
      }
      const FaceTerm term =
          reference_face_term(p, corner[0], corner[1], corner[2], u[0], u[1], u[2], d, s.snap, s.epsilon);
      if (term.kind == FaceTerm::on_face) {
        reference |= 1u << l;
      } else if (term.kind == FaceTerm::add) {
        for (int k = 0; k < 3; ++k) acc[static_cast<std::size_t>(r.v[k] * lanes + l)] += term.w[k];
      }
    }
  }
  return reference;
}

// The lanes in `reference` (of the first `count`) on the scalar path, written into W.
void reference_lanes(const Setup& s, Scratch& scratch, const MatrixX3d& P, Weights& W, std::ptrdiff_t i,
                     unsigned reference) {
  for (; reference != 0; reference &= reference - 1) {
    const int l = std::countr_zero(reference);
    const Eigen::Index row = static_cast<Eigen::Index>(i + l);
    point_weights(P.row(row).transpose(), *s.cage, s.snap, s.epsilon, scratch.ref_w.data(), scratch.ref_u.data(),
                  scratch.ref_d.data());
    for (Eigen::Index j = 0; j < s.nc; ++j) W(row, j) = scratch.ref_w[static_cast<std::size_t>(j)];
  }
}

using RangeKernel = void (*)(const Setup&, Scratch&, const MatrixX3d&, Weights&, std::ptrdiff_t, std::ptrdiff_t,
                             Progress&);

// ------------------------------------------------------------------------------------------------
// The kernel once per instruction set (namespaces portable, avx2, avx512, with Cephes' arctangent
// constants, used in the kernel's edge_terms), cpu_has and kernel_for: see
// simd_lanes.h.
#define SEMCAGE_SIMD_KERNEL_INC "core/mean_value_coordinates_kernel.inc"
#include "core/simd_lanes.h"
#undef SEMCAGE_SIMD_KERNEL_INC

}  // namespace

bool mvc_kernel_available(MvcKernel kernel) { return cpu_has(kernel); }

MvcKernel mvc_best_kernel() {
  static const MvcKernel best = cpu_has(MvcKernel::avx512) ? MvcKernel::avx512
                                : cpu_has(MvcKernel::avx2) ? MvcKernel::avx2
                                                           : MvcKernel::portable;
  return best;
}

const char* mvc_kernel_name(MvcKernel kernel) {
  switch (kernel) {
    case MvcKernel::automatic:
      return "automatic";
    case MvcKernel::reference:
      return "reference";
    case MvcKernel::portable:
      return "portable";
    case MvcKernel::avx2:
      return "avx2";
    case MvcKernel::avx512:
      return "avx512";
  }
  return "unknown";
}

Weights mean_value_coordinates(const MatrixX3d& P, const Mesh& cage, const MvcOptions& options) {
  check_face_indices(cage, "cage");
  const Eigen::Index np = P.rows(), nc = cage.num_vertices();
  Weights W(np, nc);
  advise_huge_pages(W.data(), static_cast<std::size_t>(W.size()) * sizeof(double));
  const double snap = options.epsilon * bounding_box_diagonal(cage.V);
  std::atomic<std::int64_t> done{0};
  const std::thread::id caller = std::this_thread::get_id();
  MvcKernel kernel = options.kernel;
  if (kernel == MvcKernel::automatic || !cpu_has(kernel)) kernel = mvc_best_kernel();
  if (nc == 0 || cage.num_faces() == 0) kernel = MvcKernel::reference;

  if (kernel == MvcKernel::reference) {
    parallel_for_blocks(
        np,
        [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
          std::vector<Eigen::Vector3d> u(static_cast<std::size_t>(nc));
          std::vector<double> d(static_cast<std::size_t>(nc)), w(static_cast<std::size_t>(nc));
          Progress progress{&options, &done, caller, np};
          for (std::ptrdiff_t i = begin; i < end; ++i) {
            point_weights(P.row(i).transpose(), cage, snap, options.epsilon, w.data(), u.data(), d.data());
            for (Eigen::Index j = 0; j < nc; ++j) W(i, j) = w[static_cast<std::size_t>(j)];
            progress.add(1);
          }
        },
        options.threads, 16);
  } else {
    const Setup setup = make_setup(cage, snap, options.epsilon);
    const KernelChoice choice = kernel_for(kernel);
    // A thread only for at least 2^18 point-triangle pairs (about a millisecond in the kernels):
    // below that, starting one costs more than it saves.
    const std::ptrdiff_t min_points = std::max<std::ptrdiff_t>(16, (std::ptrdiff_t{1} << 18) / cage.num_faces());
    parallel_for_blocks(
        np,
        [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
          Scratch scratch(setup, choice.lanes);
          Progress progress{&options, &done, caller, np};
          choice.run(setup, scratch, P, W, begin, end, progress);
        },
        options.threads, min_points);
  }
  if (options.progress) options.progress(np, np);
  return W;
}

}  // namespace semcage
