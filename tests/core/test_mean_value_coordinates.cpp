#include "semcage/core/mean_value_coordinates.h"

#include <Eigen/Geometry>
#include <atomic>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.h"

namespace semcage {
namespace {

struct NamedCage {
  const char* name;
  Mesh cage;
};

std::vector<NamedCage> cages() {
  Mesh stretched = test::icosahedron(2.0);
  stretched.V.col(0) *= 3.0;  // anisotropic: long thin triangles
  return {{"box", test::box()},
          {"icosahedron", test::icosahedron()},
          {"star", test::star_bipyramid()},
          {"stretched icosahedron", stretched},
          {"torus", test::torus(12, 6)}};
}

/// Every implementation this CPU runs: the scalar reference path and the blocked kernels.
std::vector<MvcKernel> kernels() {
  std::vector<MvcKernel> k;
  for (MvcKernel kernel : {MvcKernel::reference, MvcKernel::portable, MvcKernel::avx2, MvcKernel::avx512})
    if (mvc_kernel_available(kernel)) k.push_back(kernel);
  return k;
}

Weights mvc(const MatrixX3d& P, const Mesh& cage, MvcKernel kernel, unsigned threads = 0) {
  MvcOptions options;
  options.kernel = kernel;
  options.threads = threads;
  return mean_value_coordinates(P, cage, options);
}

/// Points spread over the cage's bounding box, enlarged so that some lie outside.
MatrixX3d random_points(const Mesh& cage, int n, unsigned seed) {
  std::mt19937 rng(seed);
  const Eigen::RowVector3d lo = cage.V.colwise().minCoeff(), hi = cage.V.colwise().maxCoeff();
  const Eigen::RowVector3d c = 0.5 * (lo + hi), half = 0.75 * (hi - lo);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) P(i, k) = c(k) + half(k) * u(rng);
  return P;
}

/// Points exactly on faces (random barycentric), on edges (midpoints and random), and on vertices.
MatrixX3d surface_points(const Mesh& cage, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::RowVector3d> pts;
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
    double s = u(rng), t = u(rng);
    if (s + t > 1.0) s = 1.0 - s, t = 1.0 - t;
    pts.push_back(a + s * (b - a) + t * (c - a));
    pts.push_back(0.5 * (a + b));
    pts.push_back(a + u(rng) * (c - a));
  }
  for (Eigen::Index v = 0; v < cage.num_vertices(); ++v) pts.push_back(cage.V.row(v));
  MatrixX3d P(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i];
  return P;
}

void expect_coordinates(const Weights& W, const MatrixX3d& P, const Mesh& cage, const char* name) {
  ASSERT_EQ(W.rows(), P.rows());
  ASSERT_EQ(W.cols(), cage.num_vertices());
  ASSERT_TRUE(W.allFinite()) << name;
  const double tol = 1e-9 * bounding_box_diagonal(cage.V);
  const Eigen::VectorXd sums = W.rowwise().sum();
  EXPECT_LT((sums.array() - 1.0).abs().maxCoeff(), 1e-12) << name << ": partition of unity";
  const MatrixX3d R = W * cage.V;
  EXPECT_LT((R - P).rowwise().norm().maxCoeff(), tol) << name << ": linear reproduction";
}

}  // namespace

TEST(MeanValueCoordinates, PartitionOfUnityAndLinearReproduction) {
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    for (const auto& [name, cage] : cages()) {
      const MatrixX3d P = random_points(cage, 2000, 7);
      expect_coordinates(mvc(P, cage, kernel), P, cage, name);
    }
  }
}

TEST(MeanValueCoordinates, PointsOnFacesEdgesAndVertices) {
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    for (const auto& [name, cage] : cages()) {
      const MatrixX3d P = surface_points(cage, 11);
      expect_coordinates(mvc(P, cage, kernel), P, cage, name);
    }
  }
}

TEST(MeanValueCoordinates, LagrangePropertyAtCageVertices) {
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    for (const auto& [name, cage] : cages()) {
      const Weights W = mvc(cage.V, cage, kernel);
      EXPECT_LT((W - Weights::Identity(cage.num_vertices(), cage.num_vertices())).cwiseAbs().maxCoeff(), 1e-12) << name;
    }
  }
}

TEST(MeanValueCoordinates, OnFaceIsBarycentricAndOnEdgeIsLinear) {
  const Mesh cage = test::icosahedron();
  const int a = cage.F(0, 0), b = cage.F(0, 1), c = cage.F(0, 2);
  MatrixX3d P(2, 3);
  P.row(0) = 0.2 * cage.V.row(a) + 0.3 * cage.V.row(b) + 0.5 * cage.V.row(c);
  P.row(1) = 0.25 * cage.V.row(a) + 0.75 * cage.V.row(b);
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    const Weights W = mvc(P, cage, kernel);
    EXPECT_NEAR(W(0, a), 0.2, 1e-12);
    EXPECT_NEAR(W(0, b), 0.3, 1e-12);
    EXPECT_NEAR(W(0, c), 0.5, 1e-12);
    EXPECT_NEAR(W(1, a), 0.25, 1e-12);
    EXPECT_NEAR(W(1, b), 0.75, 1e-12);
    EXPECT_NEAR(W.row(0).cwiseAbs().sum(), 1.0, 1e-12);  // nothing elsewhere
    EXPECT_NEAR(W.row(1).cwiseAbs().sum(), 1.0, 1e-12);
  }
}

MatrixX3d points_near_surface(const Mesh& cage, int where) {
  std::vector<Eigen::RowVector3d> pts;
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).normalized();
    const Eigen::RowVector3d base = where == 0 ? (a + b + c) / 3.0 : where == 1 ? 0.5 * (a + b) : a;
    for (double e = 1e-3; e > 1e-16; e *= 0.3)
      for (double side : {-1.0, 1.0}) pts.push_back(base + side * e * n);
  }
  MatrixX3d P(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i];
  return P;
}

TEST(MeanValueCoordinates, NearFacesStaysAccurate) {
  // Points at distances from 1e-3 down to 1e-16 above and below face centres.
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    for (const auto& [name, cage] : cages()) {
      const MatrixX3d P = points_near_surface(cage, 0);
      expect_coordinates(mvc(P, cage, kernel), P, cage, name);
    }
  }
}

TEST(MeanValueCoordinates, NearEdgesAndVerticesLosesAtMostOneDigit) {
  // Known limit: within ~1e-8 of the diagonal from a cage edge, the two triangles beside it
  // contribute O(1/distance) terms that cancel, so rounding grows; measured worst case 2.1e-8 of
  // the diagonal (stretched icosahedron, ~1e-9 from an edge). Points closer than 1e-10 snap to the edge's interpolant.
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    for (const auto& [name, cage] : cages())
      for (int where : {1, 2}) {
        const MatrixX3d P = points_near_surface(cage, where);
        const Weights W = mvc(P, cage, kernel);
        ASSERT_TRUE(W.allFinite()) << name;
        EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12) << name;
        EXPECT_LT((W * cage.V - P).rowwise().norm().maxCoeff(), 3e-8 * bounding_box_diagonal(cage.V)) << name;
      }
  }
}

TEST(MeanValueCoordinates, AffineInvariance) {
  const Eigen::Matrix3d A = (Eigen::Matrix3d() << 1.2, 0.3, -0.1, 0.0, 0.8, 0.4, 0.2, -0.5, 1.1).finished();
  const Eigen::RowVector3d t(0.3, -2.0, 5.0);
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    for (const auto& [name, cage] : cages()) {
      const MatrixX3d P = random_points(cage, 500, 3);
      const Weights W = mvc(P, cage, kernel);
      const MatrixX3d AC = (cage.V * A.transpose()).rowwise() + t;
      const MatrixX3d AP = (P * A.transpose()).rowwise() + t;
      EXPECT_LT((W * AC - AP).rowwise().norm().maxCoeff(), 1e-9 * bounding_box_diagonal(AC)) << name;
      // The coordinates themselves are invariant under similarity transforms of the whole scene.
      Mesh moved = cage;
      const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      moved.V = ((2.5 * cage.V * R.transpose()).rowwise() + t);
      const MatrixX3d moved_P = (2.5 * P * R.transpose()).rowwise() + t;
      EXPECT_LT((mvc(moved_P, moved, kernel) - W).cwiseAbs().maxCoeff(), 1e-9) << name;
    }
  }
}

TEST(MeanValueCoordinates, InsideAConvexCageWeightsArePositive) {
  const Mesh cage = test::icosahedron();
  MatrixX3d P = 0.3 * random_points(cage, 500, 5);  // well inside (|p| < 0.67 < inradius 0.79)
  const Weights W = mean_value_coordinates(P, cage);
  EXPECT_GT(W.minCoeff(), 0.0);
}

TEST(MeanValueCoordinates, ConcaveCageCanGiveNegativeWeights) {
  // The documented behaviour that `parts` must cope with: MVC is not positive in concave cages.
  const Mesh cage = test::star_bipyramid(5, 1.0, 0.2, 0.3);
  const MatrixX3d P = random_points(cage, 3000, 9);
  const Weights W = mean_value_coordinates(P, cage);
  EXPECT_LT(W.minCoeff(), 0.0);
  expect_coordinates(W, P, cage, "sharp star");
}

TEST(MeanValueCoordinates, ThreadCountDoesNotChangeTheResult) {
  // Enough points for four threads in the kernels (which want 2^18 point-triangle pairs each),
  // and an odd number, so the threads' ranges, and so the kernels' blocks, start at odd offsets.
  const Mesh cage = test::star_bipyramid();
  const MatrixX3d P = random_points(cage, 30001, 13);
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    const Weights one = mvc(P, cage, kernel, 1);
    EXPECT_EQ(one, mvc(P, cage, kernel, 3));
    EXPECT_EQ(one, mvc(P, cage, kernel, 4));
  }
}

TEST(MeanValueCoordinates, FarAwayPointsAreFinite) {
  const Mesh cage = test::box();
  MatrixX3d P(3, 3);
  P << 1e6, 0, 0, 0, -1e8, 3, 1e3, 1e3, 1e3;
  for (MvcKernel kernel : kernels()) {
    SCOPED_TRACE(mvc_kernel_name(kernel));
    const Weights W = mvc(P, cage, kernel);
    ASSERT_TRUE(W.allFinite());
    EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-9);
  }
}

// ------------------------------------------------------------------------------------------------
// The blocked kernels against the scalar path they fall back to.

/// The scalar robust path, point by point, straight from mean_value_coordinates_point.
Weights scalar_path(const MatrixX3d& P, const Mesh& cage) {
  const Eigen::Index nc = cage.num_vertices();
  const double snap = MvcOptions{}.epsilon * bounding_box_diagonal(cage.V);
  std::vector<Eigen::Vector3d> u(static_cast<std::size_t>(nc));
  std::vector<double> d(static_cast<std::size_t>(nc)), w(static_cast<std::size_t>(nc));
  Weights W(P.rows(), nc);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    mean_value_coordinates_point(P.row(i).transpose(), cage, snap, MvcOptions{}.epsilon, w.data(), u.data(), d.data());
    for (Eigen::Index j = 0; j < nc; ++j) W(i, j) = w[static_cast<std::size_t>(j)];
  }
  return W;
}

/// Points that stress the kernels' decisions: exactly on vertices, edges and faces; 1e-2 down to
/// 1e-16 of the diagonal from them (off the face, and within the face's plane across an edge,
/// where the scalar path decides between "on the face" and "in its plane, outside"); in the
/// planes of faces far outside them; random inside and outside; a diagonal away. (Farther out
/// both paths lose digits to cancellation between the cage's near and far sides, the scalar path
/// more: see KernelsAreAsAccurateAsTheScalarPath.)
MatrixX3d hard_points(const Mesh& cage, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::RowVector3d> pts;
  const double diag = bounding_box_diagonal(cage.V);
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).normalized();
    const Eigen::RowVector3d across = (b - a).cross(n).normalized();  // in the plane, away from c
    double s = u(rng), t = u(rng);
    if (s + t > 1.0) s = 1.0 - s, t = 1.0 - t;
    const Eigen::RowVector3d inside = a + s * (b - a) + t * (c - a), on_edge = a + u(rng) * (b - a);
    pts.push_back(inside);
    pts.push_back(on_edge);
    pts.push_back(0.5 * (a + b));
    for (double e = 1e-2; e > 1e-16; e *= 0.1)
      for (double side : {-1.0, 1.0}) {
        pts.push_back(inside + side * e * diag * n);
        pts.push_back(on_edge + side * e * diag * n);
        pts.push_back(on_edge + side * e * diag * across);
        pts.push_back(a + side * e * diag * (n + across));
      }
    // In the face's plane, well outside it, and just off that plane.
    const Eigen::RowVector3d in_plane = a + (1.5 + u(rng)) * (b - a) + (u(rng) - 0.5) * (c - a);
    for (double e : {0.0, 1e-14, 1e-10, 1e-6, 1e-4})
      for (double side : {-1.0, 1.0}) pts.push_back(in_plane + side * e * diag * n);
  }
  for (Eigen::Index v = 0; v < cage.num_vertices(); ++v) pts.push_back(cage.V.row(v));
  const MatrixX3d R = random_points(cage, 600, seed + 1);
  for (Eigen::Index i = 0; i < R.rows(); ++i) pts.push_back(R.row(i));
  const Eigen::RowVector3d centre = 0.5 * (cage.V.colwise().minCoeff() + cage.V.colwise().maxCoeff());
  for (double far : {1.0}) pts.push_back(centre + far * diag * Eigen::RowVector3d(0.6, -0.48, 0.64));
  MatrixX3d P(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i];
  return P;
}

TEST(MeanValueCoordinates, KernelsAgreeWithTheScalarPath) {
  // Where the kernels' vector form and the scalar path's formulas are both well conditioned they
  // agree to rounding (typically 1e-14); everywhere else the kernels use the scalar path itself.
  // Tolerance: 4e-12 of the row's l1 norm (1 for positive weights, more outside a concave cage).
  // It cannot be much tighter, as the scalar path is not more accurate than that itself: the
  // worst point here (stretched icosahedron, in the plane of a face, 1.9 half-widths outside)
  // differs by 2.9e-12 while the scalar path is off by 5.9e-12 and the kernels by at most 1.9e-12
  // (against quad precision).
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = hard_points(cage, 17);
    const Weights ref = scalar_path(P, cage);
    const Eigen::VectorXd scale = ref.cwiseAbs().rowwise().sum().cwiseMax(1.0);
    for (MvcKernel kernel : kernels()) {
      const Weights W = mvc(P, cage, kernel);
      ASSERT_TRUE(W.allFinite()) << name << ", " << mvc_kernel_name(kernel);
      Eigen::Index row = 0;
      const double worst = ((W - ref).cwiseAbs().rowwise().maxCoeff().array() / scale.array()).maxCoeff(&row);
      EXPECT_LT(worst, 4e-12) << name << ", " << mvc_kernel_name(kernel) << ": row " << row << " of " << P.rows()
                              << " at (" << P.row(row) << ")";
    }
  }
}

/// Figure 4 of Ju et al. in long double (64-bit mantissa): the truth for points away from the
/// cage's surface and planes, where the formulas' cancellation is the only source of error.
Weights extended_precision(const MatrixX3d& P, const Mesh& cage) {
  using V3 = Eigen::Matrix<long double, 3, 1>;
  const Eigen::Index nc = cage.num_vertices();
  Weights W(P.rows(), nc);
  std::vector<V3> u(static_cast<std::size_t>(nc));
  std::vector<long double> d(static_cast<std::size_t>(nc)), w(static_cast<std::size_t>(nc));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const V3 x = P.row(i).transpose().cast<long double>();
    for (Eigen::Index j = 0; j < nc; ++j) {
      const V3 v = cage.V.row(j).transpose().cast<long double>() - x;
      d[static_cast<std::size_t>(j)] = v.norm();
      u[static_cast<std::size_t>(j)] = v / v.norm();
      w[static_cast<std::size_t>(j)] = 0.0L;
    }
    for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
      const std::size_t idx[3] = {static_cast<std::size_t>(cage.F(f, 0)), static_cast<std::size_t>(cage.F(f, 1)),
                                  static_cast<std::size_t>(cage.F(f, 2))};
      long double theta[3], sn[3], c[3], s[3];
      for (int k = 0; k < 3; ++k) {
        const V3 &a = u[idx[(k + 1) % 3]], &b = u[idx[(k + 2) % 3]];
        theta[k] = 2.0L * std::atan2((a - b).norm(), (a + b).norm());
        sn[k] = std::sin(theta[k]);
      }
      const long double h = 0.5L * (theta[0] + theta[1] + theta[2]);
      const long double det = u[idx[0]].dot(u[idx[1]].cross(u[idx[2]]));
      bool skip = false;
      for (int k = 0; k < 3; ++k) {
        const long double denom = sn[(k + 1) % 3] * sn[(k + 2) % 3];
        c[k] = 2.0L * std::sin(h) * std::sin(h - theta[k]) / denom - 1.0L;
        s[k] = det / denom;
        skip = skip || denom <= 1e-10L || std::abs(s[k]) <= 1e-10L;
      }
      if (skip) continue;
      for (int k = 0; k < 3; ++k) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        w[idx[k]] += (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) / (d[idx[k]] * sn[k1] * s[k2]);
      }
    }
    long double sum = 0.0L;
    for (long double wj : w) sum += wj;
    for (Eigen::Index j = 0; j < nc; ++j) W(i, j) = static_cast<double>(w[static_cast<std::size_t>(j)] / sum);
  }
  return W;
}

TEST(MeanValueCoordinates, KernelsAreAsAccurateAsTheScalarPath) {
  // The kernels' vector form loses fewer digits than Figure 4 where both lose some: outside a
  // concave cage, and farther out, where the near and far sides of the cage cancel. On these
  // points the scalar path's worst error (at 30 diagonals) is 1e-8 (box) to 3e-5 (star), the
  // kernels' 2.5 to 35 times smaller; they must never be worse than the scalar path (margin 2).
  for (const auto& [name, cage] : cages()) {
    MatrixX3d P = random_points(cage, 300, 43);
    const double diag = bounding_box_diagonal(cage.V);
    const Eigen::RowVector3d centre = 0.5 * (cage.V.colwise().minCoeff() + cage.V.colwise().maxCoeff());
    const std::vector<double> far = {2.0, 5.0, 30.0};
    P.conservativeResize(P.rows() + static_cast<Eigen::Index>(far.size()), 3);
    for (std::size_t k = 0; k < far.size(); ++k)
      P.row(P.rows() - 1 - static_cast<Eigen::Index>(k)) =
          centre + far[k] * diag * Eigen::RowVector3d(0.6, -0.48, 0.64);
    const Weights truth = extended_precision(P, cage);
    const double scalar = (scalar_path(P, cage) - truth).cwiseAbs().maxCoeff();
    for (MvcKernel kernel : kernels()) {
      const double error = (mvc(P, cage, kernel) - truth).cwiseAbs().maxCoeff();
      EXPECT_LE(error, 2.0 * scalar + 1e-14)
          << name << ", " << mvc_kernel_name(kernel) << " (scalar path: " << scalar << ")";
    }
  }
}

TEST(MeanValueCoordinates, KernelsAgreeOnFinerCages) {
  // Larger cages (more chunks of triangles, recycled edge slots) with points spread over them.
  for (const Mesh& cage : {test::torus(40, 16), test::torus(25, 8, 1.0, 0.6)}) {
    const MatrixX3d P = random_points(cage, 1500, 23);
    const Weights ref = scalar_path(P, cage);
    const Eigen::VectorXd scale = ref.cwiseAbs().rowwise().sum().cwiseMax(1.0);
    for (MvcKernel kernel : kernels()) {
      const Weights W = mvc(P, cage, kernel);
      EXPECT_LT(((W - ref).cwiseAbs().rowwise().maxCoeff().array() / scale.array()).maxCoeff(), 2e-12)
          << cage.num_vertices() << " vertices, " << mvc_kernel_name(kernel);
    }
  }
}

TEST(MeanValueCoordinates, KernelsHandleDegenerateCageTriangles) {
  // A zero-area triangle (a repeated corner) and a needle added to a closed box: no
  // contribution on the scalar path, and the kernels must not divide by its zero normal.
  Mesh cage = test::box();
  cage.F.conservativeResize(cage.num_faces() + 2, 3);
  cage.F.row(cage.num_faces() - 2) << 0, 1, 1;
  cage.F.row(cage.num_faces() - 1) << 0, 7, 0;
  const MatrixX3d P = hard_points(test::box(), 29);
  const Weights ref = scalar_path(P, cage);
  for (MvcKernel kernel : kernels()) {
    const Weights W = mvc(P, cage, kernel);
    ASSERT_TRUE(W.allFinite()) << mvc_kernel_name(kernel);
    Eigen::Index row = 0, col = 0;
    EXPECT_LT((W - ref).cwiseAbs().maxCoeff(&row, &col), 2e-12)
        << mvc_kernel_name(kernel) << ": row " << row << " at (" << P.row(row) << ")";
  }
}

TEST(MeanValueCoordinates, NonFinitePointsGetTheScalarPathsAnswer) {
  // Not a documented input, but it must not poison the other points of the kernel's block.
  const Mesh cage = test::icosahedron();
  MatrixX3d P = random_points(cage, 19, 31);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  P.row(3) << nan, 0.0, 0.0;
  P.row(9) << 0.0, inf, 0.0;
  P.row(10) << -inf, nan, 1.0;
  const Weights ref = scalar_path(P, cage);
  for (MvcKernel kernel : kernels()) {
    const Weights W = mvc(P, cage, kernel);
    for (Eigen::Index i : {3, 9, 10}) EXPECT_EQ(W.row(i), ref.row(i)) << mvc_kernel_name(kernel) << ", row " << i;
    EXPECT_LT((W - ref).cwiseAbs().maxCoeff(), 1e-12) << mvc_kernel_name(kernel);
  }
}

TEST(MeanValueCoordinates, FaceIndicesOutOfRangeAreRefused) {
  // A caller's mistake, found once per call before any face is read.
  Mesh cage = test::box();
  cage.F(3, 1) = 8;
  const MatrixX3d P = MatrixX3d::Zero(2, 3);
  for (MvcKernel kernel : kernels()) {
    try {
      mvc(P, cage, kernel);
      ADD_FAILURE() << mvc_kernel_name(kernel) << ": face index 8 of an 8-vertex cage was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "cage face 3: face index 8 out of range (0..7)") << mvc_kernel_name(kernel);
    }
  }
  cage.F(3, 1) = -1;
  std::vector<Eigen::Vector3d> u(8);
  std::vector<double> d(8), w(8);
  EXPECT_THROW(mean_value_coordinates_point(Eigen::Vector3d::Zero(), cage, 1e-10, 1e-10, w.data(), u.data(), d.data()),
               std::invalid_argument);
}

TEST(MeanValueCoordinates, KernelsReportProgress) {
  const Mesh cage = test::torus(12, 6);
  const MatrixX3d P = random_points(cage, 6000, 37);
  for (MvcKernel kernel : kernels()) {
    MvcOptions options;
    options.kernel = kernel;
    options.threads = 2;  // 6000 points x 144 triangles: two threads in the kernels too
    std::int64_t last = -1, calls = 0;
    bool increasing = true;
    options.progress = [&](std::int64_t done, std::int64_t total) {
      EXPECT_EQ(total, P.rows());
      increasing = increasing && done >= last && done <= total;
      last = done;
      ++calls;
    };
    mean_value_coordinates(P, cage, options);
    EXPECT_TRUE(increasing) << mvc_kernel_name(kernel);
    EXPECT_EQ(last, P.rows()) << mvc_kernel_name(kernel);
    EXPECT_GT(calls, 1) << mvc_kernel_name(kernel);
  }
}

TEST(MeanValueCoordinates, KernelNamesAndAvailability) {
  EXPECT_TRUE(mvc_kernel_available(MvcKernel::automatic));
  EXPECT_TRUE(mvc_kernel_available(MvcKernel::reference));
  EXPECT_TRUE(mvc_kernel_available(MvcKernel::portable));
  EXPECT_TRUE(mvc_kernel_available(mvc_best_kernel()));
  EXPECT_NE(mvc_best_kernel(), MvcKernel::automatic);
  EXPECT_NE(mvc_best_kernel(), MvcKernel::reference);
  EXPECT_STREQ(mvc_kernel_name(MvcKernel::avx512), "avx512");
  // A kernel the CPU lacks falls back to the best one it has.
  const Mesh cage = test::box();
  const MatrixX3d P = random_points(cage, 50, 41);
  for (MvcKernel kernel : {MvcKernel::avx2, MvcKernel::avx512})
    EXPECT_LT((mvc(P, cage, kernel) - mvc(P, cage, MvcKernel::reference)).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace semcage

#include "semcage/io/mesh_io.h"

namespace semcage {

TEST(MeanValueCoordinates, SeedModelsReproduceTheirRestPose) {
  SEMCAGE_REQUIRE_SEED();
  for (const char* model : {"hand", "bob", "teapot"}) {
    const Mesh mesh = io::read_mesh(test::seed_path(std::string(model) + ".obj"));
    const Mesh cage = io::read_mesh(test::seed_path(std::string(model) + "_cage.obj"));
    const Weights W = mean_value_coordinates(mesh.V, cage);
    ASSERT_TRUE(W.allFinite()) << model;
    EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12) << model;
    EXPECT_LT((W * cage.V - mesh.V).rowwise().norm().maxCoeff(), 1e-9 * bounding_box_diagonal(mesh.V)) << model;
  }
}

}  // namespace semcage
