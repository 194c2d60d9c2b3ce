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
#include <string>
#include <vector>

#include "semcage/core/cage_check.h"
#include "semcage/core/error.h"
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
  std::int64_t size() const { return std::int64_t{n[0]} * n[1] * n[2]; }
  std::int64_t index(int i, int j, int k) const { return i + std::int64_t{n[0]} * (j + std::int64_t{n[1]} * k); }
  Eigen::Vector3d position(int i, int j, int k) const { return origin + h * Eigen::Vector3d(i, j, k); }
};

std::string grid_name(const Grid& g) {
  return std::to_string(g.n[0]) + " x " + std::to_string(g.n[1]) + " x " + std::to_string(g.n[2]) + " nodes";
}

}  // namespace

Eigen::MatrixXd harmonic_coordinates(const MatrixX3d& P, const Mesh& cage, const HarmonicOptions& options,
                                     HarmonicReport* report) {
  using Clock = std::chrono::steady_clock;
  const Eigen::Index nc = cage.num_vertices();
  const int nf = static_cast<int>(cage.num_faces());
  if (nc == 0 || nf == 0)
    throw InputError(kWhere,
                     "the cage is empty (" + std::to_string(nc) + " vertices, " + std::to_string(nf) + " faces)");
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (cage.F(f, k) < 0 || cage.F(f, k) >= nc)
        throw InputError(kWhere, "cage face " + std::to_string(f) + " has vertex index " +
                                     std::to_string(cage.F(f, k)) + " out of range (cage has " + std::to_string(nc) +
                                     " vertices)");
  if (options.resolution < 4)
    throw InputError(kWhere, "grid resolution " + std::to_string(options.resolution) + " is below 4 cells");
  if (!cage.V.allFinite()) throw InputError(kWhere, "the cage has a non-finite vertex coordinate");

  // ---- Grid over the bounding box, kMargin cells on every side.
  const Eigen::Vector3d lo = cage.V.colwise().minCoeff().transpose(), hi = cage.V.colwise().maxCoeff().transpose();
  const double longest = (hi - lo).maxCoeff();
  if (!(longest > 0.0)) throw InputError(kWhere, "the cage's bounding box has zero size");
  Grid g;
  g.h = longest / options.resolution;
  g.origin = lo - kMargin * g.h * Eigen::Vector3d::Ones();
  double nodes = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil((hi(a) - lo(a)) / g.h - 1e-7) + 2.0 * kMargin;
    nodes *= cells + 1.0;
    g.n[a] = static_cast<int>(std::min(cells + 1.0, 2e9));
  }
  const std::string name = grid_name(g);
  // Per node: kind, closest face, unknown index (int32), squared distance (double).
  require_memory(nodes * 17.0,
                 "harmonic coordinates grid at resolution " + std::to_string(options.resolution) + ", " + name, kWhere);
  if (nodes >= static_cast<double>(std::numeric_limits<int>::max()))
    throw InputError(kWhere, "harmonic coordinates grid, " + name + ", has more nodes than 32-bit indices address");
  const std::int64_t nn = g.size();
  const unsigned threads = thread_count(options.threads);

  // ---- 1. Band: distances to the cage for nodes within r_out, rasterised per triangle.
  const double r_in = 0.5 * std::sqrt(3.0) * g.h, r_out = std::sqrt(3.0) * g.h;
  std::vector<double> dist2(static_cast<std::size_t>(nn), std::numeric_limits<double>::infinity());
  std::vector<int> face(static_cast<std::size_t>(nn), -1);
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

  // ---- 2. Kinds: band by distance; the rest by connected region and one winding number each.
  std::vector<Node> kind(static_cast<std::size_t>(nn), Node::exterior);
  std::vector<int> region(static_cast<std::size_t>(nn), -1);  // later: index of the unknown
  std::vector<std::int64_t> representative;
  {
    std::vector<std::int64_t> queue;
    const double r_in2 = r_in * r_in;
    for (std::int64_t id = 0; id < nn; ++id)
      if (dist2[id] <= r_in2) kind[id] = Node::band;
    const std::int64_t stride[3] = {1, g.n[0], std::int64_t{g.n[0]} * g.n[1]};
    // A region that reaches the grid's border is outside whatever its winding number (which an
    // open or hostile cage can push to 1/2 even there): so no unknown lies on the border, and
    // every unknown has its six neighbours in the grid.
    std::vector<char> on_border;
    for (std::int64_t seed = 0; seed < nn; ++seed) {
      if (kind[seed] == Node::band || region[seed] >= 0) continue;
      const int r = static_cast<int>(representative.size());
      representative.push_back(seed);
      on_border.push_back(0);
      region[seed] = r;
      queue.assign(1, seed);
      while (!queue.empty()) {
        const std::int64_t id = queue.back();
        queue.pop_back();
        const int ijk[3] = {static_cast<int>(id % g.n[0]), static_cast<int>((id / g.n[0]) % g.n[1]),
                            static_cast<int>(id / stride[2])};
        for (int axis = 0; axis < 3; ++axis)
          for (int s = -1; s <= 1; s += 2) {
            const int q = ijk[axis] + s;
            if (q < 0 || q >= g.n[axis]) {
              on_border.back() = 1;
              continue;
            }
            const std::int64_t nb = id + s * stride[axis];
            if (kind[nb] == Node::band || region[nb] >= 0) continue;
            region[nb] = r;
            queue.push_back(nb);
          }
      }
    }
    MatrixX3d rep(static_cast<Eigen::Index>(representative.size()), 3);
    for (std::size_t r = 0; r < representative.size(); ++r) {
      const std::int64_t id = representative[r];
      rep.row(static_cast<Eigen::Index>(r)) =
          g.position(static_cast<int>(id % g.n[0]), static_cast<int>((id / g.n[0]) % g.n[1]),
                     static_cast<int>(id / stride[2]))
              .transpose();
    }
    const Eigen::VectorXd wn = winding_numbers(rep, cage, threads);
    // An inside-out cage has winding -1 inside: classify by magnitude.
    const double r_out2 = r_out * r_out;
    for (std::int64_t id = 0; id < nn; ++id) {
      if (kind[id] == Node::band) continue;
      if (!on_border[region[id]] && std::abs(wn(region[id])) >= 0.5)
        kind[id] = Node::inside;
      else if (dist2[id] <= r_out2)
        kind[id] = Node::shell;
    }
  }

  // ---- 3. Unknowns, matrix and right-hand sides.
  std::vector<std::int64_t> unknown_node;
  std::size_t band_count = 0;
  for (std::int64_t id = 0; id < nn; ++id) {
    if (kind[id] == Node::inside)
      unknown_node.push_back(id);
    else if (kind[id] == Node::band)
      ++band_count;
  }
  std::fill(region.begin(), region.end(), -1);  // from here on: the unknown's index (grid order)
  for (std::size_t u = 0; u < unknown_node.size(); ++u) region[unknown_node[u]] = static_cast<int>(u);
  const Eigen::Index nu = static_cast<Eigen::Index>(unknown_node.size());
  {
    // B, X and the transposed X for evaluation are nu by #C; A and its incomplete factor hold
    // at most 7 and 4 nonzeros a row (12 bytes each); the result is #P by #C.
    const double u = static_cast<double>(nu);
    const double bytes = 3.0 * dense_weight_bytes(u, static_cast<double>(nc)) + 12.0 * 11.0 * u +
                         dense_weight_bytes(static_cast<double>(P.rows()), static_cast<double>(nc));
    require_memory(bytes,
                   "harmonic coordinates solve, " + std::to_string(nu) + " unknowns of a " + name + " grid x " +
                       std::to_string(nc) + " cage vertices",
                   kWhere);
  }

  // A neighbour of an unknown is an unknown or a band node on a closed cage; on anything else
  // (an open cage, rounding) it is still given its closest-point value, so the system stays
  // well posed.
  const std::int64_t stride[3] = {1, g.n[0], std::int64_t{g.n[0]} * g.n[1]};
  auto node_position = [&](std::int64_t id) {
    return g.position(static_cast<int>(id % g.n[0]), static_cast<int>((id / g.n[0]) % g.n[1]),
                      static_cast<int>(id / stride[2]));
  };
  auto boundary_value = [&](std::int64_t id, int* f, double bary[3]) {
    const Eigen::Vector3d x = node_position(id);
    if (face[id] >= 0) {
      *f = face[id];
      closest_point_triangle(x, corner(cage, *f, 0), corner(cage, *f, 1), corner(cage, *f, 2), bary);
    } else {
      *f = closest_face(x, cage, bary);
    }
  };
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(nu) * 7);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nu, nc);
  for (Eigen::Index u = 0; u < nu; ++u) {
    const std::int64_t id = unknown_node[static_cast<std::size_t>(u)];
    triplets.emplace_back(static_cast<int>(u), static_cast<int>(u), 6.0);
    for (int axis = 0; axis < 3; ++axis)
      for (int s = -1; s <= 1; s += 2) {
        const std::int64_t nb = id + s * stride[axis];  // unknowns are never on the border
        if (kind[nb] == Node::inside) {
          if (region[nb] < u) continue;  // each pair once, both halves (A * p reads the full matrix)
          triplets.emplace_back(static_cast<int>(region[nb]), static_cast<int>(u), -1.0);
          triplets.emplace_back(static_cast<int>(u), static_cast<int>(region[nb]), -1.0);
        } else {
          int f;
          double bary[3];
          boundary_value(nb, &f, bary);
          for (int k = 0; k < 3; ++k) B(u, cage.F(f, k)) += bary[k];
        }
      }
  }
  Eigen::SparseMatrix<double> A(nu, nu);
  A.setFromTriplets(triplets.begin(), triplets.end());
  triplets = {};

  // ---- Solve: one incomplete factorisation, column blocks in parallel, PCG per column.
  const auto t0 = Clock::now();
  Eigen::MatrixXd X(nu, nc);
  int iterations = 0;
  double max_residual = 0.0;
  if (nu > 0) {
    Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>> ic(A);
    if (ic.info() != Eigen::Success)
      throw InputError(kWhere, "the Laplace matrix of the " + name + " grid could not be factorised");
    std::vector<double> residual(static_cast<std::size_t>(nc), 0.0);
    std::vector<int> column_iterations(static_cast<std::size_t>(nc), 0);
    const int max_iterations = static_cast<int>(std::min<Eigen::Index>(nu, 100000));
    parallel_for_blocks(
        nc,
        [&](std::ptrdiff_t c0, std::ptrdiff_t c1) {
          Eigen::VectorXd r(nu), z(nu), p(nu), Ap(nu), x(nu);
          for (std::ptrdiff_t c = c0; c < c1; ++c) {
            const double b_norm = B.col(c).cwiseAbs().maxCoeff();
            const double target = options.tolerance * b_norm;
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
            X.col(c) = x;
            column_iterations[static_cast<std::size_t>(c)] = it;
            residual[static_cast<std::size_t>(c)] = b_norm > 0.0 ? r_norm / b_norm : 0.0;
          }
        },
        threads, 1);
    iterations = *std::max_element(column_iterations.begin(), column_iterations.end());
    max_residual = *std::max_element(residual.begin(), residual.end());
  }
  const double solve_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  B.resize(0, 0);
  A = Eigen::SparseMatrix<double>();

  // ---- 4. Trilinear interpolation (node values contiguous per node: X transposed).
  const Eigen::MatrixXd Xt = X.transpose();
  X.resize(0, 0);
  Eigen::MatrixXd W(P.rows(), nc);
  parallel_for_blocks(
      P.rows(),
      [&](std::ptrdiff_t p0, std::ptrdiff_t p1) {
        Eigen::VectorXd w(nc);
        for (std::ptrdiff_t p = p0; p < p1; ++p) {
          const Eigen::Vector3d x = P.row(p).transpose();
          w.setZero();
          const Eigen::Vector3d s = (x - g.origin) / g.h;
          int cell[3];
          bool interpolate = x.allFinite();
          for (int a = 0; a < 3 && interpolate; ++a) {
            if (!(s(a) >= 0.0 && s(a) <= g.n[a] - 1))
              interpolate = false;
            else
              cell[a] = std::min(static_cast<int>(s(a)), g.n[a] - 2);
          }
          std::int64_t ids[8];
          double tw[8];
          if (interpolate) {
            const Eigen::Vector3d t(s(0) - cell[0], s(1) - cell[1], s(2) - cell[2]);
            for (int q = 0; q < 8 && interpolate; ++q) {
              const int di = q & 1, dj = (q >> 1) & 1, dk = (q >> 2) & 1;
              ids[q] = g.index(cell[0] + di, cell[1] + dj, cell[2] + dk);
              tw[q] = (di ? t(0) : 1.0 - t(0)) * (dj ? t(1) : 1.0 - t(1)) * (dk ? t(2) : 1.0 - t(2));
              interpolate = kind[ids[q]] != Node::exterior;
            }
          }
          if (interpolate) {
            for (int q = 0; q < 8; ++q) {
              if (tw[q] == 0.0) continue;
              if (kind[ids[q]] == Node::inside) {
                w += tw[q] * Xt.col(region[ids[q]]);
              } else {
                int f;
                double bary[3];
                boundary_value(ids[q], &f, bary);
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

  if (report) {
    report->nx = g.n[0], report->ny = g.n[1], report->nz = g.n[2];
    report->interior_cells = static_cast<std::size_t>(nu);
    report->boundary_cells = band_count;
    report->iterations = iterations;
    report->solve_seconds = solve_seconds;
    report->max_residual = max_residual;
  }
  return W;
}

}  // namespace semcage
