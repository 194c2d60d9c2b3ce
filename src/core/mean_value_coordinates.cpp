// Mean value coordinates for closed triangle meshes.
// T. Ju, S. Schaefer, J. Warren, "Mean value coordinates for closed triangular meshes",
// ACM Transactions on Graphics 24(3) (SIGGRAPH 2005), §3.2 and the pseudo-code of Figure 4.
//
// Departures from the pseudo-code, all for robustness:
// - angles between unit vectors are 2·atan2(|a-b|, |a+b|) instead of 2·asin(|a-b|/2), which loses
//   half the digits near pi (the case that decides whether the point lies on a face);
// - c_i is clamped to [-1, 1] before sqrt(1 - c_i^2);
// - a triangle whose spherical projection is degenerate (the point in its plane, outside it) is
//   skipped, as in the paper, but tested on sin(theta) too so no division by zero can occur;
// - the final sum is checked; a non-normalisable point falls back to its nearest cage vertex.
#include "core/mean_value_coordinates.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/parallel.h"

namespace semcage {
namespace {

double angle_between_unit(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return 2.0 * std::atan2((a - b).norm(), (a + b).norm());
}

}  // namespace

bool mean_value_coordinates_point(const Eigen::Vector3d& x, const Mesh& cage, double snap,
                                  double epsilon, double* w, Eigen::Vector3d* u, double* d) {
  const Eigen::Index nc = cage.num_vertices();

  Eigen::Index nearest = 0;
  for (Eigen::Index j = 0; j < nc; ++j) {
    const Eigen::Vector3d v = cage.V.row(j).transpose() - x;
    d[j] = v.norm();
    if (d[j] < d[nearest]) nearest = j;
  }
  std::fill(w, w + nc, 0.0);
  if (nc == 0) return false;
  if (d[nearest] <= snap) {  // on a cage vertex: Lagrange property
    w[nearest] = 1.0;
    return true;
  }
  for (Eigen::Index j = 0; j < nc; ++j) u[j] = (cage.V.row(j).transpose() - x) / d[j];

  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const int idx[3] = {cage.F(f, 0), cage.F(f, 1), cage.F(f, 2)};
    const Eigen::Vector3d& u0 = u[idx[0]];
    const Eigen::Vector3d& u1 = u[idx[1]];
    const Eigen::Vector3d& u2 = u[idx[2]];
    // On (or within `snap` of) this triangle: its linear interpolant, the limit of MVC there.
    // Tested on the plane distance rather than on the angle sum, which only falls below pi
    // quadratically in the distance and so cannot see points closer than ~1e-8.
    const Eigen::Vector3d p0 = cage.V.row(idx[0]), p1 = cage.V.row(idx[1]), p2 = cage.V.row(idx[2]);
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
          std::fill(w, w + nc, 0.0);
          w[idx[0]] = b0, w[idx[1]] = b1, w[idx[2]] = b2;
          return true;
        }
      }
    }
    // theta[k] is the angle opposite corner k, between the other two unit vectors.
    const double theta[3] = {angle_between_unit(u1, u2), angle_between_unit(u2, u0),
                             angle_between_unit(u0, u1)};
    const double h = 0.5 * (theta[0] + theta[1] + theta[2]);
    const double sin_theta[3] = {std::sin(theta[0]), std::sin(theta[1]), std::sin(theta[2])};
    // sin(phi_k) = det[u0 u1 u2] / (sin theta_{k+1} sin theta_{k-1}) (spherical law of sines);
    // computed from the determinant, not as sqrt(1 - c^2), which has no digits left when x is
    // near the triangle's plane.
    const double det = u0.dot(u1.cross(u2));
    double c[3], s[3];
    bool coplanar = false;
    for (int k = 0; k < 3; ++k) {
      const double denom = sin_theta[(k + 1) % 3] * sin_theta[(k + 2) % 3];
      if (denom <= epsilon) {
        coplanar = true;
        break;
      }
      c[k] = std::clamp(2.0 * std::sin(h) * std::sin(h - theta[k]) / denom - 1.0, -1.0, 1.0);
      s[k] = std::clamp(det / denom, -1.0, 1.0);
      if (std::abs(s[k]) <= epsilon) {
        coplanar = true;
        break;
      }
    }
    if (coplanar) continue;  // x in the triangle's plane, outside it: no contribution
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      w[idx[k]] += (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) /
                   (d[idx[k]] * sin_theta[k1] * s[k2]);
    }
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

Weights mean_value_coordinates(const MatrixX3d& P, const Mesh& cage, const MvcOptions& options) {
  const Eigen::Index np = P.rows(), nc = cage.num_vertices();
  Weights W(np, nc);
  const double snap = options.epsilon * bounding_box_diagonal(cage.V);
  std::atomic<std::int64_t> done{0};
  const std::thread::id caller = std::this_thread::get_id();
  parallel_for_blocks(
      np,
      [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
        std::vector<Eigen::Vector3d> u(static_cast<std::size_t>(nc));
        std::vector<double> d(static_cast<std::size_t>(nc)), w(static_cast<std::size_t>(nc));
        for (std::ptrdiff_t i = begin; i < end; ++i) {
          mean_value_coordinates_point(P.row(i).transpose(), cage, snap, options.epsilon, w.data(),
                                       u.data(), d.data());
          for (Eigen::Index j = 0; j < nc; ++j) W(i, j) = w[static_cast<std::size_t>(j)];
          if (options.progress && ((i - begin) & 255) == 255) {
            const auto n = done.fetch_add(256) + 256;
            if (std::this_thread::get_id() == caller) options.progress(n, np);
          }
        }
      },
      options.threads, 16);
  if (options.progress) options.progress(np, np);
  return W;
}

}  // namespace semcage
