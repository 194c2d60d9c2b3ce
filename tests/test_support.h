#pragma once
// Shared test helpers: where the seed data and samples are, small meshes built in code.

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>
#include <unistd.h>

#include "semcage/core/cage_check.h"
#include "semcage/core/mesh.h"

namespace semcage::test {

/// Random weights (#n by #c) with rows summing to 1, as generalized barycentric coordinates do:
/// each entry u^power for u uniform in [low, 1) (low < 0 gives negative weights, as MVC's in
/// concave cages; power 3 makes most of them small, as far from their cage vertex), then each
/// row divided by its sum.
inline Eigen::MatrixXd random_weights(Eigen::Index n, Eigen::Index c, std::mt19937& rng, double low = -0.2,
                                      int power = 1) {
  std::uniform_real_distribution<double> u(low, 1.0);
  Eigen::MatrixXd W(n, c);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < c; ++j) W(i, j) = std::pow(u(rng), power);
  for (Eigen::Index i = 0; i < n; ++i) W.row(i) /= W.row(i).sum();
  return W;
}

/// The command prefix that runs a program under an Xvfb server of its own with one screen of
/// `screen` ("1280x720x24"): tests/with-xvfb, whose server picks its own free display number, so
/// tests run at once (ctest -j) never share one. It exits 125 when no server could start.
inline std::string with_xvfb(const std::string& screen) { return std::string(SEMCAGE_WITH_XVFB) + " " + screen + " "; }

inline std::string seed_path(const std::string& file) { return std::string(SEMCAGE_SEED_DIR) + "/" + file; }

/// Skips the current test, with the reason, when the authors' seed data is not beside the repo.
#define SEMCAGE_REQUIRE_SEED()                                                    \
  do {                                                                            \
    if (!std::filesystem::exists(::semcage::test::seed_path("hand.obj")))         \
      GTEST_SKIP() << "seed data not found at " SEMCAGE_SEED_DIR                  \
                      " (the authors' models are read from ../shared/data/seed)"; \
  } while (0)

/// Debian's assimp-testmodels: meshes of many formats made by others, and malformed files.
inline const std::string kAssimpModels = "/usr/share/assimp/models";

/// Skips the current test, with the reason, when assimp-testmodels is not installed.
#define SEMCAGE_REQUIRE_ASSIMP_MODELS()                                                              \
  do {                                                                                               \
    if (!std::filesystem::exists(::semcage::test::kAssimpModels + "/OBJ/spider.obj"))                \
      GTEST_SKIP() << ::semcage::test::kAssimpModels                                                 \
                   << " is missing: apt-get install assimp-testmodels (scripts/setup.sh test does)"; \
  } while (0)

/// An axis-aligned box [lo, hi]^3 as 12 outward-facing triangles (8 vertices).
inline Mesh box(double lo = -1.0, double hi = 1.0) {
  Mesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << ((i & 1) ? hi : lo), ((i & 2) ? hi : lo), ((i & 4) ? hi : lo);
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,     // z = hi
      0, 1, 4, 1, 5, 4,     // y = lo
      2, 6, 3, 3, 6, 7,     // y = hi
      0, 4, 2, 2, 4, 6,     // x = lo
      1, 3, 5, 3, 7, 5;     // x = hi
  return m;
}

}  // namespace semcage::test

namespace semcage::test {

/// A concave, closed bipyramid over an n-pointed star (radii r_out, r_in alternating), apexes
/// at z = +-h. Faces outward. 2n + 2 vertices, 4n faces.
inline Mesh star_bipyramid(int points = 5, double r_out = 1.0, double r_in = 0.4, double h = 0.8) {
  const int n = 2 * points;
  Mesh m;
  m.V.resize(n + 2, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / n, r = (i % 2) ? r_in : r_out;
    m.V.row(i) << r * std::cos(a), r * std::sin(a), 0.0;
  }
  m.V.row(n) << 0, 0, h;
  m.V.row(n + 1) << 0, 0, -h;
  m.F.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    m.F.row(i) << n, i, (i + 1) % n;
    m.F.row(n + i) << n + 1, (i + 1) % n, i;
  }
  return m;
}

/// The regular icosahedron of circumradius r (12 vertices, 20 faces), faces outward.
/// A torus around the z axis (nu x nv vertices, 2 nu nv triangles facing outwards): concave,
/// genus one.
inline Mesh torus(int nu, int nv, double R = 1.0, double r = 0.4) {
  Mesh m;
  m.V.resize(nu * nv, 3);
  m.F.resize(2 * nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2.0 * 3.14159265358979323846 * i / nu, b = 2.0 * 3.14159265358979323846 * j / nv;
      m.V.row(i * nv + j) << (R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a), r * std::sin(b);
    }
  int f = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      m.F.row(f++) << a, b, c;
      m.F.row(f++) << a, c, d;
    }
  return m;
}

/// n random points of the cage's bounding box that the cage encloses (winding number, computed
/// independently of any coordinates, above 0.999), from `oversample` x n candidates: fewer when
/// the cage fills little of its box.
inline MatrixX3d points_inside(const Mesh& cage, int n, unsigned seed, int oversample = 10) {
  std::mt19937 rng(seed);
  const Eigen::RowVector3d lo = cage.V.colwise().minCoeff(), hi = cage.V.colwise().maxCoeff();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  MatrixX3d C(oversample * n, 3);
  for (Eigen::Index i = 0; i < C.rows(); ++i)
    for (int k = 0; k < 3; ++k) C(i, k) = lo(k) + (hi(k) - lo(k)) * u(rng);
  const Eigen::VectorXd w = winding_numbers(C, cage);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < C.rows() && static_cast<int>(keep.size()) < n; ++i)
    if (w(i) > 0.999) keep.push_back(i);
  MatrixX3d P(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = C.row(keep[i]);
  return P;
}

/// A similarity of space for edit tests: a translation, a rotation about a slanted axis, a uniform
/// `scale`.
inline Eigen::Affine3d similarity(double scale = 1.5) {
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.translate(Eigen::Vector3d(0.3, -1.2, 2.0));
  T.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  T.scale(scale);
  return T;
}

/// `mesh` with every vertex mapped by T.
inline Mesh transformed(const Mesh& mesh, const Eigen::Affine3d& T) {
  Mesh out = mesh;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    out.V.row(i) = (T * Eigen::Vector3d(mesh.V.row(i).transpose())).transpose();
  return out;
}

inline Mesh icosahedron(double r = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0, s = r / std::sqrt(1.0 + t * t);
  Mesh m;
  m.V.resize(12, 3);
  m.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1,
      -t, 0, 1;
  m.V *= s;
  m.F.resize(20, 3);
  m.F << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3,
      4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  return m;
}

}  // namespace semcage::test
