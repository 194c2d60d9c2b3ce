// Harmonic coordinates on a regular grid.
// P. Joshi, M. Meyer, T. DeRose, B. Green, T. Sanocki, "Harmonic coordinates for character
// articulation", ACM Transactions on Graphics 26(3) (SIGGRAPH 2007), §3-4.
//
// The paper classifies the cells of a regular grid as interior, boundary (the cage passes
// through them) and exterior, fixes the boundary cells to the cage's piecewise-linear boundary
// values and relaxes the Laplace equation on the interior ones. Here the unknowns sit on grid
// nodes and the steps are:
//
// 1. Band. Every node within r_in = sqrt(3)/2 h of the cage surface (the circumradius of a cell
//    centred on the node, so every node whose cell the cage touches) is a boundary node. Its
//    distance, closest triangle and barycentric coordinates come from rasterising each triangle's
//    bounding box (grown by r_out = sqrt(3) h) into the grid, in z slabs, one per thread.
// 2. Inside/outside. If a grid edge joins nodes on different sides of the (closed) cage, the
//    cage crosses it, so one of its ends lies within h/2 < r_in of the surface: the band
//    separates inside from outside in the 6-neighbourhood. So the non-band nodes fall into
//    connected regions each wholly inside or outside, and the generalized winding number of one
//    node per region classifies the whole region (exact, and one winding number per region
//    instead of one per node).
// 3. Laplace. On the inside nodes, 6 u_i - sum of the six neighbours = 0, the band neighbours
//    moved to the right-hand side. The matrix (6 on the diagonal, -1 off it) is a symmetric
//    diagonally dominant M-matrix, hence SPD and inverse-positive: the discrete maximum
//    principle gives weights in [0, 1], and since the band values of the #C columns sum to 1 at
//    every node and the all-ones vector solves the summed system, the rows sum to 1. One
//    incomplete Cholesky factorisation of A (Eigen's IncompleteCholesky, grid order, which
//    preconditions better than a fill-reducing order) serves all #C right-hand sides, each
//    solved by preconditioned conjugate gradients, column blocks on several threads (the
//    factor's solve only reads it). A complete sparse factorisation is exact but far slower on
//    3D grids: Eigen's SimplicialLDLT (AMD) took 43 s to factor the 60k unknowns of the critter
//    at resolution 64, where PCG solves all 42 columns in under 3 s (65 iterations).
// 4. Evaluation. Trilinear interpolation of the eight nodes of the point's cell. Outside nodes
//    within r_out of the cage also carry the closest-point boundary value, which makes every cell
//    that holds a point of the cage's interior fully valued: such a cell corner c outside the
//    cage is joined to the point by a segment of length <= sqrt(3) h that crosses the cage.
//
// Reproduction: the coordinate functions x, y, z are discretely harmonic (the 7-point stencil is
// exact on linear functions) and trilinear interpolation reproduces them too, so the error of
// W * cage.V at a point is at most the largest error of a node value it sees, which is the
// distance from a valued node to its closest point on the cage: <= r_in for band nodes, hence
// (maximum principle) for inside nodes, and <= r_out for the outside shell. So the error is at
// most sqrt(3) h, O(1 / resolution).
#include "semcage/core/harmonic_coordinates.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "semcage/core/cage_check.h"
#include "semcage/core/memory.h"
#include "core/parallel.h"

namespace semcage {
namespace {

constexpr const char* kWhere = "harmonic_coordinates";
constexpr int kMargin = 2;  // grid cells between the cage's bounding box and the grid's border

// Closest point of triangle (a, b, c) to x, as barycentric coordinates (sum 1, >= 0); returns the
// squared distance. Inside the triangle's projection: the orthogonal projection; else the nearest
// of the three edges' closest points. A zero-area triangle is handled by the edges alone.
double closest_point_triangle(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, double bary[3]) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ax = x - a;
  const Eigen::Vector3d n = ab.cross(ac);
  const double nn = n.squaredNorm();
  if (nn > 0.0) {
    // Barycentrics of the projection of x: sub-triangle areas against the normal.
    const double u = (b - x).cross(c - x).dot(n) / nn;  // weight of a
    const double v = (c - x).cross(a - x).dot(n) / nn;  // weight of b
    const double w = 1.0 - u - v;
    if (u >= 0.0 && v >= 0.0 && w >= 0.0) {
      bary[0] = u, bary[1] = v, bary[2] = w;
      const double h = n.dot(ax);
      return h * h / nn;
    }
  }
  // On an edge: clamp the parameter of x's projection onto each edge line.
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d* p[3] = {&a, &b, &c};
  for (int e = 0; e < 3; ++e) {
    const int i = e, j = (e + 1) % 3;
    const Eigen::Vector3d d = *p[j] - *p[i];
    const double dd = d.squaredNorm();
    const double t = dd > 0.0 ? std::clamp(d.dot(x - *p[i]) / dd, 0.0, 1.0) : 0.0;
    const double dist2 = (*p[i] + t * d - x).squaredNorm();
    if (dist2 < best) {
      best = dist2;
      bary[0] = bary[1] = bary[2] = 0.0;
      bary[i] = 1.0 - t;
      bary[j] = t;
    }
  }
  return best;
}

Eigen::Vector3d corner(const Mesh& cage, int f, int k) { return cage.V.row(cage.F(f, k)).transpose(); }

// The closest triangle of the whole cage (brute force): for points outside the grid's shell.
int closest_face(const Eigen::Vector3d& x, const Mesh& cage, double bary[3]) {
  double best = std::numeric_limits<double>::infinity();
  int best_face = 0;
  for (int f = 0; f < cage.num_faces(); ++f) {
    double b[3];
    const double d2 = closest_point_triangle(x, corner(cage, f, 0), corner(cage, f, 1), corner(cage, f, 2), b);
    if (d2 < best) {
      best = d2, best_face = f;
      std::copy(b, b + 3, bary);
    }
  }
  return best_face;
}

enum class Node : std::uint8_t {
  exterior,  ///< outside, farther than r_out from the cage: no value
  shell,     ///< outside, within r_out: the closest-point boundary value (for interpolation only)
  band,      ///< within r_in of the cage: Dirichlet node
  inside,    ///< an unknown of the Laplace solve
};

struct Grid {
  Eigen::Vector3d origin;
  double h = 0.0;
  int n[3] = {0, 0, 0};
  std::int64_t stride[3] = {1, 0, 0};  ///< index steps between neighbours along x, y, z
  std::int64_t size() const { return std::int64_t{n[0]} * n[1] * n[2]; }
  std::int64_t index(int i, int j, int k) const { return i + std::int64_t{n[0]} * (j + std::int64_t{n[1]} * k); }
  Eigen::Vector3d position(int i, int j, int k) const { return origin + h * Eigen::Vector3d(i, j, k); }
  Eigen::Vector3d node_position(std::int64_t id) const {
    return position(static_cast<int>(id % n[0]), static_cast<int>((id / n[0]) % n[1]),
                    static_cast<int>(id / stride[2]));
  }
};

std::string grid_name(const Grid& g) {
  return std::to_string(g.n[0]) + " x " + std::to_string(g.n[1]) + " x " + std::to_string(g.n[2]) + " nodes";
}

// A caller's mistake: std::invalid_argument, "harmonic_coordinates: what is wrong".
[[noreturn]] void refuse(const std::string& detail) {
  throw std::invalid_argument(std::string(kWhere) + ": " + detail);
}

// The caller's preconditions: a cage with vertices, faces, valid face indices and finite coordinates; a resolution
// >= 4.
void check_arguments(const Mesh& cage, const HarmonicOptions& options) {
  const Eigen::Index nc = cage.num_vertices();
  const int nf = static_cast<int>(cage.num_faces());
  if (nc == 0 || nf == 0)
    refuse("the cage is empty (" + std::to_string(nc) + " vertices, " + std::to_string(nf) + " faces)");
  check_face_indices(cage, "cage");
  if (options.resolution < 4) refuse("grid resolution " + std::to_string(options.resolution) + " is below 4 cells");
  if (!cage.V.allFinite()) refuse("the cage has a non-finite vertex coordinate");
}

// The grid over the cage's bounding box, kMargin cells on every side; refuses one that would not fit in memory or
// that 32-bit indices cannot address.
Grid make_grid(const Mesh& cage, int resolution) {
  const Eigen::Vector3d lo = cage.V.colwise().minCoeff().transpose(), hi = cage.V.colwise().maxCoeff().transpose();
  const double longest = (hi - lo).maxCoeff();
  if (!(longest > 0.0)) refuse("the cage's bounding box has zero size");
  Grid g;
  g.h = longest / resolution;
  g.origin = lo - kMargin * g.h * Eigen::Vector3d::Ones();
  double nodes = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil((hi(a) - lo(a)) / g.h - 1e-7) + 2.0 * kMargin;
    nodes *= cells + 1.0;
    g.n[a] = static_cast<int>(std::min(cells + 1.0, 2e9));
  }
  g.stride[1] = g.n[0];
  g.stride[2] = std::int64_t{g.n[0]} * g.n[1];
  const std::string name = grid_name(g);
  // Per node: kind, closest face, unknown index (int32), squared distance (double).
  require_memory(nodes * 17.0, "harmonic coordinates grid at resolution " + std::to_string(resolution) + ", " + name,
                 kWhere);
  if (nodes >= static_cast<double>(std::numeric_limits<int>::max()))
    refuse("harmonic coordinates grid, " + name + ", has more nodes than 32-bit indices address");
  return g;
}

// Step 1's result: per node, the squared distance to the cage and the closest face for nodes within r_out of it
// (elsewhere infinity and -1).
struct Band {
  double r_in = 0.0, r_out = 0.0;
  std::vector<double> dist2;
  std::vector<int> face;
};

// Step 1: distances to the cage for nodes within r_out, rasterised per triangle, in z slabs on several threads.
Band rasterise_band(const Mesh& cage, const Grid& g, unsigned threads) {
  const int nf = static_cast<int>(cage.num_faces());
  const std::int64_t nn = g.size();
  const double r_out = std::sqrt(3.0) * g.h;
  Band band{0.5 * std::sqrt(3.0) * g.h, r_out,
            std::vector<double>(static_cast<std::size_t>(nn), std::numeric_limits<double>::infinity()),
            std::vector<int>(static_cast<std::size_t>(nn), -1)};
  std::vector<double>& dist2 = band.dist2;
  std::vector<int>& face = band.face;
  auto node_range = [&](double a, double b, int axis, int* first, int* last) {
    *first = std::max(0, static_cast<int>(std::ceil((a - g.origin(axis)) / g.h)));
    *last = std::min(g.n[axis] - 1, static_cast<int>(std::floor((b - g.origin(axis)) / g.h)));
  };
  parallel_for_blocks(
      g.n[2],
      [&](std::ptrdiff_t z0, std::ptrdiff_t z1) {
        for (int f = 0; f < nf; ++f) {
          const Eigen::Vector3d a = corner(cage, f, 0), b = corner(cage, f, 1), c = corner(cage, f, 2);
          const Eigen::Vector3d tlo = a.cwiseMin(b).cwiseMin(c).array() - r_out;
          const Eigen::Vector3d thi = a.cwiseMax(b).cwiseMax(c).array() + r_out;
          int i0, i1, j0, j1, k0, k1;
          node_range(tlo(0), thi(0), 0, &i0, &i1);
          node_range(tlo(1), thi(1), 1, &j0, &j1);
          node_range(tlo(2), thi(2), 2, &k0, &k1);
          k0 = std::max<int>(k0, static_cast<int>(z0));
          k1 = std::min<int>(k1, static_cast<int>(z1) - 1);
          Eigen::Vector3d normal = (b - a).cross(c - a);
          const double area2 = normal.norm();
          if (area2 > 0.0) normal /= area2;
          for (int k = k0; k <= k1; ++k)
            for (int j = j0; j <= j1; ++j)
              for (int i = i0; i <= i1; ++i) {
                const Eigen::Vector3d x = g.position(i, j, k);
                if (area2 > 0.0 && std::abs(normal.dot(x - a)) > r_out) continue;
                double bary[3];
                const double d2 = closest_point_triangle(x, a, b, c, bary);
                const std::int64_t id = g.index(i, j, k);
                if (d2 < dist2[id]) dist2[id] = d2, face[id] = f;
              }
        }
      },
      threads, 2);
  return band;
}

// The connected regions (6-neighbourhood) of the nodes that are not band nodes.
struct Regions {
  std::vector<int> region;                   ///< per node: its region, -1 for band nodes
  std::vector<std::int64_t> representative;  ///< per region: its first node in grid order
  std::vector<char> on_border;               ///< per region: whether it reaches the grid's border
};

// Step 2's flood fill: the regions of the non-band nodes, by depth-first search from each unlabelled node.
Regions label_regions(const Grid& g, const std::vector<Node>& kind) {
  const std::int64_t nn = g.size();
  Regions out;
  out.region.assign(static_cast<std::size_t>(nn), -1);
  std::vector<int>& region = out.region;
  std::vector<std::int64_t> queue;
  for (std::int64_t seed = 0; seed < nn; ++seed) {
    if (kind[seed] == Node::band || region[seed] >= 0) continue;
    const int r = static_cast<int>(out.representative.size());
    out.representative.push_back(seed);
    out.on_border.push_back(0);
    region[seed] = r;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const std::int64_t id = queue.back();
      queue.pop_back();
      const int ijk[3] = {static_cast<int>(id % g.n[0]), static_cast<int>((id / g.n[0]) % g.n[1]),
                          static_cast<int>(id / g.stride[2])};
      for (int axis = 0; axis < 3; ++axis)
        for (int s = -1; s <= 1; s += 2) {
          const int q = ijk[axis] + s;
          if (q < 0 || q >= g.n[axis]) {
            out.on_border.back() = 1;
            continue;
          }
          const std::int64_t nb = id + s * g.stride[axis];
          if (kind[nb] == Node::band || region[nb] >= 0) continue;
          region[nb] = r;
          queue.push_back(nb);
        }
    }
  }
  return out;
}

// Step 2: the kind of every node: band by distance; the rest by connected region and one winding number each.
std::vector<Node> classify_nodes(const Grid& g, const Band& band, const Mesh& cage, unsigned threads) {
  const std::int64_t nn = g.size();
  std::vector<Node> kind(static_cast<std::size_t>(nn), Node::exterior);
  const double r_in2 = band.r_in * band.r_in;
  for (std::int64_t id = 0; id < nn; ++id)
    if (band.dist2[id] <= r_in2) kind[id] = Node::band;
  // A region that reaches the grid's border is outside whatever its winding number (which an
  // open or hostile cage can push to 1/2 even there): so no unknown lies on the border, and
  // every unknown has its six neighbours in the grid.
  const Regions regions = label_regions(g, kind);
  MatrixX3d rep(static_cast<Eigen::Index>(regions.representative.size()), 3);
  for (std::size_t r = 0; r < regions.representative.size(); ++r)
    rep.row(static_cast<Eigen::Index>(r)) = g.node_position(regions.representative[r]).transpose();
  const Eigen::VectorXd wn = winding_numbers(rep, cage, threads);
  // An inside-out cage has winding -1 inside: classify by magnitude.
  const double r_out2 = band.r_out * band.r_out;
  for (std::int64_t id = 0; id < nn; ++id) {
    if (kind[id] == Node::band) continue;
    const int r = regions.region[id];
    if (!regions.on_border[r] && std::abs(wn(r)) >= 0.5)
      kind[id] = Node::inside;
    else if (band.dist2[id] <= r_out2)
      kind[id] = Node::shell;
  }
  return kind;
}

// Step 3's unknowns: the inside nodes, numbered in grid order.
struct Unknowns {
  std::vector<std::int64_t> node;  ///< per unknown: its grid node
  std::vector<int> index;          ///< per grid node: its unknown's index, -1 for other nodes
  std::size_t band_count = 0;      ///< how many band (Dirichlet) nodes there are
  Eigen::Index count() const { return static_cast<Eigen::Index>(node.size()); }
};

Unknowns number_unknowns(const std::vector<Node>& kind) {
  Unknowns out;
  const auto nn = static_cast<std::int64_t>(kind.size());
  for (std::int64_t id = 0; id < nn; ++id) {
    if (kind[id] == Node::inside)
      out.node.push_back(id);
    else if (kind[id] == Node::band)
      ++out.band_count;
  }
  out.index.assign(kind.size(), -1);
  for (std::size_t u = 0; u < out.node.size(); ++u) out.index[out.node[u]] = static_cast<int>(u);
  return out;
}

// Refuses a Laplace solve of nu unknowns for #C cage vertices and #P points that would not fit in memory.
void require_solve_memory(Eigen::Index nu, Eigen::Index nc, Eigen::Index np, const std::string& name) {
  // B, X and the transposed X for evaluation are nu by #C; A and its incomplete factor hold
  // at most 7 and 4 nonzeros a row (12 bytes each); the result is #P by #C.
  const double u = static_cast<double>(nu);
  const double bytes = 3.0 * dense_weight_bytes(u, static_cast<double>(nc)) + 12.0 * 11.0 * u +
                       dense_weight_bytes(static_cast<double>(np), static_cast<double>(nc));
  require_memory(bytes,
                 "harmonic coordinates solve, " + std::to_string(nu) + " unknowns of a " + name + " grid x " +
                     std::to_string(nc) + " cage vertices",
                 kWhere);
}

// The cage's boundary function at node id's closest point on the cage: that triangle f and the barycentric
// coordinates of the point in it (the band's face where it has one, else the closest of all).
void boundary_value(const Grid& g, const Mesh& cage, const Band& band, std::int64_t id, int* f, double bary[3]) {
  const Eigen::Vector3d x = g.node_position(id);
  if (band.face[id] >= 0) {
    *f = band.face[id];
    closest_point_triangle(x, corner(cage, *f, 0), corner(cage, *f, 1), corner(cage, *f, 2), bary);
  } else {
    *f = closest_face(x, cage, bary);
  }
}

// Step 3's linear system: A (nu by nu, the 7-point stencil, symmetric) and B (nu by #C, the band's values).
struct LaplaceSystem {
  Eigen::SparseMatrix<double> A;
  Eigen::MatrixXd B;
};

LaplaceSystem assemble_laplace(const Grid& g, const Mesh& cage, const Band& band, const std::vector<Node>& kind,
                               const Unknowns& unknowns) {
  const Eigen::Index nu = unknowns.count(), nc = cage.num_vertices();
  const std::vector<int>& index = unknowns.index;
  // A neighbour of an unknown is an unknown or a band node on a closed cage; on anything else
  // (an open cage, rounding) it is still given its closest-point value, so the system stays
  // well posed.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(nu) * 7);
  LaplaceSystem system{Eigen::SparseMatrix<double>(nu, nu), Eigen::MatrixXd::Zero(nu, nc)};
  Eigen::MatrixXd& B = system.B;
  for (Eigen::Index u = 0; u < nu; ++u) {
    const std::int64_t id = unknowns.node[static_cast<std::size_t>(u)];
    triplets.emplace_back(static_cast<int>(u), static_cast<int>(u), 6.0);
    for (int axis = 0; axis < 3; ++axis)
      for (int s = -1; s <= 1; s += 2) {
        const std::int64_t nb = id + s * g.stride[axis];  // unknowns are never on the border
        if (kind[nb] == Node::inside) {
          if (index[nb] < u) continue;  // each pair once, both halves (A * p reads the full matrix)
          triplets.emplace_back(static_cast<int>(index[nb]), static_cast<int>(u), -1.0);
          triplets.emplace_back(static_cast<int>(u), static_cast<int>(index[nb]), -1.0);
        } else {
          int f;
          double bary[3];
          boundary_value(g, cage, band, nb, &f, bary);
          for (int k = 0; k < 3; ++k) B(u, cage.F(f, k)) += bary[k];
        }
      }
  }
  system.A.setFromTriplets(triplets.begin(), triplets.end());
  return system;
}

using Preconditioner = Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>;

// One thread's vectors for pcg_column, nu entries each.
struct PcgScratch {
  Eigen::VectorXd r, z, p, Ap, x;
  explicit PcgScratch(Eigen::Index nu) : r(nu), z(nu), p(nu), Ap(nu), x(nu) {}
};

// Column c of A X = B by conjugate gradients preconditioned by ic, from 0 until |r|_inf <= tolerance |b|_inf or
// max_iterations: the solution in s.x, |r|_inf / |b|_inf in *residual; returns the iterations.
int pcg_column(const Eigen::SparseMatrix<double>& A, const Preconditioner& ic, const Eigen::MatrixXd& B,
               std::ptrdiff_t c, double tolerance, int max_iterations, PcgScratch& s, double* residual) {
  Eigen::VectorXd &r = s.r, &z = s.z, &p = s.p, &Ap = s.Ap, &x = s.x;
  const double b_norm = B.col(c).cwiseAbs().maxCoeff();
  const double target = tolerance * b_norm;
  x.setZero();
  r = B.col(c);
  int it = 0;
  double r_norm = b_norm;
  if (r_norm > target) {
    z = ic.solve(r);
    p = z;
    double rz = r.dot(z);
    while (it < max_iterations) {
      Ap.noalias() = A * p;
      const double pAp = p.dot(Ap);
      if (!(pAp > 0.0)) break;  // converged to rounding
      const double alpha = rz / pAp;
      x += alpha * p;
      r -= alpha * Ap;
      ++it;
      r_norm = r.cwiseAbs().maxCoeff();
      if (r_norm <= target) break;
      z = ic.solve(r);
      const double rz_next = r.dot(z);
      p = z + (rz_next / rz) * p;
      rz = rz_next;
    }
  }
  *residual = b_norm > 0.0 ? r_norm / b_norm : 0.0;
  return it;
}

// Step 3's solution X (nu by #C), with the slowest column's iterations, the largest relative residual and the time.
struct Solution {
  Eigen::MatrixXd X;
  int iterations = 0;
  double max_residual = 0.0;
  double seconds = 0.0;
};

// Step 3's solve: one incomplete factorisation, column blocks in parallel, PCG per column.
Solution solve_laplace(const LaplaceSystem& system, double tolerance, unsigned threads, const std::string& name) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Eigen::SparseMatrix<double>& A = system.A;
  const Eigen::MatrixXd& B = system.B;
  const Eigen::Index nu = A.rows(), nc = B.cols();
  Solution out;
  out.X.resize(nu, nc);
  if (nu > 0) {
    Preconditioner ic(A);
    if (ic.info() != Eigen::Success)
      throw std::runtime_error(std::string(kWhere) + ": the Laplace matrix of the " + name +
                               " grid could not be factorised");
    std::vector<double> residual(static_cast<std::size_t>(nc), 0.0);
    std::vector<int> column_iterations(static_cast<std::size_t>(nc), 0);
    const int max_iterations = static_cast<int>(std::min<Eigen::Index>(nu, 100000));
    parallel_for_blocks(
        nc,
        [&](std::ptrdiff_t c0, std::ptrdiff_t c1) {
          PcgScratch scratch(nu);
          for (std::ptrdiff_t c = c0; c < c1; ++c) {
            const auto k = static_cast<std::size_t>(c);
            column_iterations[k] = pcg_column(A, ic, B, c, tolerance, max_iterations, scratch, &residual[k]);
            out.X.col(c) = scratch.x;
          }
        },
        threads, 1);
    out.iterations = *std::max_element(column_iterations.begin(), column_iterations.end());
    out.max_residual = *std::max_element(residual.begin(), residual.end());
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

// The eight nodes of the grid cell holding x (ids) and their trilinear weights (tw); false when x is not finite,
// outside the grid, or one of the eight has no value (an exterior node).
bool cell_stencil(const Eigen::Vector3d& x, const Grid& g, const std::vector<Node>& kind, std::int64_t ids[8],
                  double tw[8]) {
  const Eigen::Vector3d s = (x - g.origin) / g.h;
  int cell[3];
  bool interpolate = x.allFinite();
  for (int a = 0; a < 3 && interpolate; ++a) {
    if (!(s(a) >= 0.0 && s(a) <= g.n[a] - 1))
      interpolate = false;
    else
      cell[a] = std::min(static_cast<int>(s(a)), g.n[a] - 2);
  }
  if (interpolate) {
    const Eigen::Vector3d t(s(0) - cell[0], s(1) - cell[1], s(2) - cell[2]);
    for (int q = 0; q < 8 && interpolate; ++q) {
      const int di = q & 1, dj = (q >> 1) & 1, dk = (q >> 2) & 1;
      ids[q] = g.index(cell[0] + di, cell[1] + dj, cell[2] + dk);
      tw[q] = (di ? t(0) : 1.0 - t(0)) * (dj ? t(1) : 1.0 - t(1)) * (dk ? t(2) : 1.0 - t(2));
      interpolate = kind[ids[q]] != Node::exterior;
    }
  }
  return interpolate;
}

// Step 4: the #P by #C weights by trilinear interpolation of the node values (Xt, #C by nu: node values contiguous
// per node); a point whose cell is not fully valued gets the boundary function at its closest point on the cage.
Eigen::MatrixXd interpolate_weights(const MatrixX3d& P, const Mesh& cage, const Grid& g, const Band& band,
                                    const std::vector<Node>& kind, const Unknowns& unknowns, const Eigen::MatrixXd& Xt,
                                    unsigned threads) {
  const Eigen::Index nc = cage.num_vertices();
  Eigen::MatrixXd W(P.rows(), nc);
  parallel_for_blocks(
      P.rows(),
      [&](std::ptrdiff_t p0, std::ptrdiff_t p1) {
        Eigen::VectorXd w(nc);
        for (std::ptrdiff_t p = p0; p < p1; ++p) {
          const Eigen::Vector3d x = P.row(p).transpose();
          w.setZero();
          std::int64_t ids[8];
          double tw[8];
          if (cell_stencil(x, g, kind, ids, tw)) {
            for (int q = 0; q < 8; ++q) {
              if (tw[q] == 0.0) continue;
              if (kind[ids[q]] == Node::inside) {
                w += tw[q] * Xt.col(unknowns.index[ids[q]]);
              } else {
                int f;
                double bary[3];
                boundary_value(g, cage, band, ids[q], &f, bary);
                for (int k = 0; k < 3; ++k) w(cage.F(f, k)) += tw[q] * bary[k];
              }
            }
          } else if (x.allFinite()) {
            double bary[3];
            const int f = closest_face(x, cage, bary);
            for (int k = 0; k < 3; ++k) w(cage.F(f, k)) += bary[k];
          } else {
            w.setConstant(std::numeric_limits<double>::quiet_NaN());
          }
          W.row(p) = w.transpose();
        }
      },
      threads, 256);
  return W;
}

}  // namespace

Eigen::MatrixXd harmonic_coordinates(const MatrixX3d& P, const Mesh& cage, const HarmonicOptions& options,
                                     HarmonicReport* report) {
  check_arguments(cage, options);
  const Grid g = make_grid(cage, options.resolution);
  const std::string name = grid_name(g);
  const unsigned threads = thread_count(options.threads);

  const Band band = rasterise_band(cage, g, threads);                     // 1. band
  const std::vector<Node> kind = classify_nodes(g, band, cage, threads);  // 2. inside / outside
  const Unknowns unknowns = number_unknowns(kind);                        // 3. Laplace
  require_solve_memory(unknowns.count(), cage.num_vertices(), P.rows(), name);
  LaplaceSystem system = assemble_laplace(g, cage, band, kind, unknowns);
  Solution solution = solve_laplace(system, options.tolerance, threads, name);
  system = LaplaceSystem();  // freed before the interpolation

  const Eigen::MatrixXd Xt = solution.X.transpose();  // 4. interpolation, node values contiguous per node
  solution.X.resize(0, 0);
  Eigen::MatrixXd W = interpolate_weights(P, cage, g, band, kind, unknowns, Xt, threads);

  if (report) {
    report->nx = g.n[0], report->ny = g.n[1], report->nz = g.n[2];
    report->interior_cells = static_cast<std::size_t>(unknowns.count());
    report->boundary_cells = unknowns.band_count;
    report->iterations = solution.iterations;
    report->solve_seconds = solution.seconds;
    report->max_residual = solution.max_residual;
  }
  return W;
}

}  // namespace semcage
