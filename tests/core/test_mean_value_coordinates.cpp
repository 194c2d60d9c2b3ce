#include "core/mean_value_coordinates.h"

#include <Eigen/Geometry>
#include <random>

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
          {"stretched icosahedron", stretched}};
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
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)),
                             c = cage.V.row(cage.F(f, 2));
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
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = random_points(cage, 2000, 7);
    expect_coordinates(mean_value_coordinates(P, cage), P, cage, name);
  }
}

TEST(MeanValueCoordinates, PointsOnFacesEdgesAndVertices) {
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = surface_points(cage, 11);
    expect_coordinates(mean_value_coordinates(P, cage), P, cage, name);
  }
}

TEST(MeanValueCoordinates, LagrangePropertyAtCageVertices) {
  for (const auto& [name, cage] : cages()) {
    const Weights W = mean_value_coordinates(cage.V, cage);
    EXPECT_LT((W - Weights::Identity(cage.num_vertices(), cage.num_vertices())).cwiseAbs().maxCoeff(),
              1e-12)
        << name;
  }
}

TEST(MeanValueCoordinates, OnFaceIsBarycentricAndOnEdgeIsLinear) {
  const Mesh cage = test::icosahedron();
  const int a = cage.F(0, 0), b = cage.F(0, 1), c = cage.F(0, 2);
  MatrixX3d P(2, 3);
  P.row(0) = 0.2 * cage.V.row(a) + 0.3 * cage.V.row(b) + 0.5 * cage.V.row(c);
  P.row(1) = 0.25 * cage.V.row(a) + 0.75 * cage.V.row(b);
  const Weights W = mean_value_coordinates(P, cage);
  EXPECT_NEAR(W(0, a), 0.2, 1e-12);
  EXPECT_NEAR(W(0, b), 0.3, 1e-12);
  EXPECT_NEAR(W(0, c), 0.5, 1e-12);
  EXPECT_NEAR(W(1, a), 0.25, 1e-12);
  EXPECT_NEAR(W(1, b), 0.75, 1e-12);
  EXPECT_NEAR(W.row(0).cwiseAbs().sum(), 1.0, 1e-12);  // nothing elsewhere
  EXPECT_NEAR(W.row(1).cwiseAbs().sum(), 1.0, 1e-12);
}

MatrixX3d points_near_surface(const Mesh& cage, int where) {
  std::vector<Eigen::RowVector3d> pts;
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)),
                             c = cage.V.row(cage.F(f, 2));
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
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = points_near_surface(cage, 0);
    expect_coordinates(mean_value_coordinates(P, cage), P, cage, name);
  }
}

TEST(MeanValueCoordinates, NearEdgesAndVerticesLosesAtMostOneDigit) {
  // Known limit: within ~1e-8 of the diagonal from a cage edge, the two triangles beside it
  // contribute O(1/distance) terms that cancel, so rounding grows; measured worst case 2.1e-8 of
  // the diagonal (stretched icosahedron, ~1e-9 from an edge). Points closer than 1e-10 snap to the edge's interpolant.
  for (const auto& [name, cage] : cages())
    for (int where : {1, 2}) {
      const MatrixX3d P = points_near_surface(cage, where);
      const Weights W = mean_value_coordinates(P, cage);
      ASSERT_TRUE(W.allFinite()) << name;
      EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12) << name;
      EXPECT_LT((W * cage.V - P).rowwise().norm().maxCoeff(), 3e-8 * bounding_box_diagonal(cage.V))
          << name;
    }
}

TEST(MeanValueCoordinates, AffineInvariance) {
  const Eigen::Matrix3d A = (Eigen::Matrix3d() << 1.2, 0.3, -0.1, 0.0, 0.8, 0.4, 0.2, -0.5, 1.1)
                                .finished();
  const Eigen::RowVector3d t(0.3, -2.0, 5.0);
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = random_points(cage, 500, 3);
    const Weights W = mean_value_coordinates(P, cage);
    const MatrixX3d AC = (cage.V * A.transpose()).rowwise() + t;
    const MatrixX3d AP = (P * A.transpose()).rowwise() + t;
    EXPECT_LT((W * AC - AP).rowwise().norm().maxCoeff(), 1e-9 * bounding_box_diagonal(AC)) << name;
    // The coordinates themselves are invariant under similarity transforms of the whole scene.
    Mesh moved = cage;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    moved.V = ((2.5 * cage.V * R.transpose()).rowwise() + t);
    const MatrixX3d moved_P = (2.5 * P * R.transpose()).rowwise() + t;
    EXPECT_LT((mean_value_coordinates(moved_P, moved) - W).cwiseAbs().maxCoeff(), 1e-9) << name;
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
  const Mesh cage = test::star_bipyramid();
  const MatrixX3d P = random_points(cage, 1000, 13);
  MvcOptions one, many;
  one.threads = 1;
  many.threads = 4;
  EXPECT_EQ(mean_value_coordinates(P, cage, one), mean_value_coordinates(P, cage, many));
}

TEST(MeanValueCoordinates, FarAwayPointsAreFinite) {
  const Mesh cage = test::box();
  MatrixX3d P(3, 3);
  P << 1e6, 0, 0, 0, -1e8, 3, 1e3, 1e3, 1e3;
  const Weights W = mean_value_coordinates(P, cage);
  ASSERT_TRUE(W.allFinite());
  EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-9);
}

}  // namespace semcage

#include "io/mesh_io.h"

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
