#include "semcage/core/harmonic_coordinates.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "semcage/core/cage_check.h"
#include "semcage/core/error.h"
#include "semcage/core/mean_value_coordinates.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage {
namespace {

double longest_side(const Mesh& cage) { return (cage.V.colwise().maxCoeff() - cage.V.colwise().minCoeff()).maxCoeff(); }

/// The a-priori reproduction bound of the header: sqrt(3) h, h = longest side / resolution.
double reproduction_bound(const Mesh& cage, int resolution) { return std::sqrt(3.0) * longest_side(cage) / resolution; }

double max_reproduction_error(const Eigen::MatrixXd& W, const MatrixX3d& P, const Mesh& cage) {
  return (W * cage.V - P).rowwise().norm().maxCoeff();
}

double max_row_sum_error(const Eigen::MatrixXd& W) { return (W.rowwise().sum().array() - 1.0).abs().maxCoeff(); }

/// Share of the entries with |w| > t.
double share_above(const Eigen::MatrixXd& W, double t) { return (W.array().abs() > t).cast<double>().mean(); }

struct NamedCage {
  const char* name;
  Mesh cage;
};

std::vector<NamedCage> cages() {
  Mesh stretched = test::icosahedron(2.0);
  stretched.V.col(0) *= 3.0;
  return {{"box", test::box()},
          {"icosahedron", test::icosahedron()},
          {"star", test::star_bipyramid()},
          {"stretched icosahedron", stretched},
          {"torus", test::torus(12, 8, 1.0, 0.45)}};
}

// The three properties of the paper's §3 over a family of cages, convex and not, genus 0 and 1:
// weights >= 0, rows summing to 1, and reproduction within the discretisation bound.
TEST(HarmonicCoordinates, PropertiesOverCages) {
  constexpr int kResolution = 24;
  for (const auto& [name, cage] : cages()) {
    SCOPED_TRACE(name);
    const MatrixX3d P = test::points_inside(cage, 200, 7, 10);
    ASSERT_GT(P.rows(), 50);
    HarmonicReport report;
    const Eigen::MatrixXd W = harmonic_coordinates(P, cage, {.resolution = kResolution}, &report);
    ASSERT_EQ(W.rows(), P.rows());
    ASSERT_EQ(W.cols(), cage.num_vertices());
    EXPECT_TRUE(W.allFinite());
    EXPECT_GE(W.minCoeff(), -1e-9);
    EXPECT_LT(max_row_sum_error(W), 1e-6);
    EXPECT_LE(max_reproduction_error(W, P, cage), reproduction_bound(cage, kResolution));
    EXPECT_GT(report.interior_cells, 0u);
    EXPECT_GT(report.boundary_cells, 0u);
    EXPECT_LE(report.max_residual, 1e-8);
    EXPECT_GT(report.iterations, 0);
    // kResolution cells along the longest side plus the two-cell margins: that many + 5 nodes.
    EXPECT_EQ(std::max({report.nx, report.ny, report.nz}), kResolution + 5);
  }
}

// The torus's hole is outside the cage: its nodes must not become unknowns. A point in the hole
// is outside, farther than a cell from the cage, so it gets its closest point's boundary values.
TEST(HarmonicCoordinates, TorusHoleStaysOutside) {
  const Mesh cage = test::torus(16, 8, 1.0, 0.45);
  MatrixX3d P(1, 3);
  P << 0.0, 0.0, 0.0;
  const Eigen::MatrixXd W = harmonic_coordinates(P, cage, {.resolution = 32});
  // The closest points of the cage to the axis form the inner equator (v = pi): a hat function
  // value on one of its faces, so the weight sits on inner-equator vertices only.
  double inner = 0.0;
  for (int i = 0; i < 16; ++i) inner += W(0, i * 8 + 4);
  EXPECT_NEAR(inner, 1.0, 1e-12);
  EXPECT_GE(W.minCoeff(), 0.0);
}

// Outside points: interpolated within about a cell of the cage, else the boundary function of
// the closest point; both non-negative and summing to 1.
TEST(HarmonicCoordinates, PointsOutsideTheCage) {
  const Mesh cage = test::box();
  MatrixX3d P(4, 3);
  P << 5.0, 0.0, 0.0,   // outside the grid; closest point (1, 0, 0), the midpoint of edge 3-5
      1.02, 0.3, -0.2,  // just outside a face: interpolated from the shell
      0.0, -40.0, 0.0,  // far away; closest point (0, -1, 0), the midpoint of edge 1-4
      0.0, 0.0, 0.0;
  const Eigen::MatrixXd W = harmonic_coordinates(P, cage, {.resolution = 16});
  EXPECT_NEAR(W(0, 3), 0.5, 1e-12);
  EXPECT_NEAR(W(0, 5), 0.5, 1e-12);
  EXPECT_NEAR(W(2, 1), 0.5, 1e-12);
  EXPECT_NEAR(W(2, 4), 0.5, 1e-12);
  EXPECT_GE(W.minCoeff(), -1e-9);
  EXPECT_LT(max_row_sum_error(W), 1e-6);
  // The centre, inside: reproduced within the bound (the faces' diagonals break the box's
  // symmetry, so the weights are not all 1/8).
  EXPECT_LE((W.row(3) * cage.V).norm(), reproduction_bound(cage, 16));
  EXPECT_GT(W.row(3).minCoeff(), 0.01);
}

// Threads split the columns; each column's solve is the same sequence of operations.
TEST(HarmonicCoordinates, ThreadCountDoesNotChangeTheResult) {
  const Mesh cage = test::star_bipyramid();
  const MatrixX3d P = test::points_inside(cage, 100, 3, 10);
  const Eigen::MatrixXd W1 = harmonic_coordinates(P, cage, {.resolution = 20, .threads = 1});
  const Eigen::MatrixXd W3 = harmonic_coordinates(P, cage, {.resolution = 20, .threads = 3});
  EXPECT_EQ((W1 - W3).cwiseAbs().maxCoeff(), 0.0);
}

// An inside-out cage (faces reversed) encloses the same region: same coordinates.
TEST(HarmonicCoordinates, InsideOutCageGivesTheSameWeights) {
  const Mesh cage = test::icosahedron();
  Mesh reversed = cage;
  reversed.F.col(1).swap(reversed.F.col(2));
  const MatrixX3d P = test::points_inside(cage, 60, 5, 10);
  const Eigen::MatrixXd W = harmonic_coordinates(P, cage, {.resolution = 16});
  const Eigen::MatrixXd R = harmonic_coordinates(P, reversed, {.resolution = 16});
  EXPECT_LT((W - R).cwiseAbs().maxCoeff(), 1e-12);
}

// A tighter tolerance gives a smaller residual and a row sum closer to 1.
TEST(HarmonicCoordinates, ToleranceControlsTheSolve) {
  const Mesh cage = test::star_bipyramid();
  const MatrixX3d P = test::points_inside(cage, 100, 9, 10);
  HarmonicReport loose, tight;
  const Eigen::MatrixXd Wl = harmonic_coordinates(P, cage, {.resolution = 24, .tolerance = 1e-4}, &loose);
  const Eigen::MatrixXd Wt = harmonic_coordinates(P, cage, {.resolution = 24, .tolerance = 1e-12}, &tight);
  EXPECT_LE(loose.max_residual, 1e-4);
  EXPECT_LE(tight.max_residual, 1e-12);
  EXPECT_LT(tight.iterations, 1000);
  EXPECT_GT(tight.iterations, loose.iterations);
  EXPECT_LT(max_row_sum_error(Wt), 1e-9);
}

// The sample critter: the properties, linear convergence of the reproduction error, and locality
// against mean value coordinates.
TEST(HarmonicCoordinates, CritterSample) {
  const Mesh mesh = io::read_mesh(SEMCAGE_SAMPLE_DIR "/critter.off");
  const Mesh cage = io::read_mesh(SEMCAGE_SAMPLE_DIR "/critter_cage.off");
  const double diag = bounding_box_diagonal(cage.V);
  double previous = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd W;
  for (const int resolution : {16, 32}) {
    SCOPED_TRACE("resolution " + std::to_string(resolution));
    HarmonicReport report;
    W = harmonic_coordinates(mesh.V, cage, {.resolution = resolution}, &report);
    const double error = max_reproduction_error(W, mesh.V, cage);
    std::cout << "[ harmonic ] critter resolution " << resolution << ": grid " << report.nx << " x " << report.ny
              << " x " << report.nz << ", " << report.interior_cells << " unknowns, " << report.boundary_cells
              << " boundary nodes, " << report.iterations << " iterations, solve " << report.solve_seconds
              << " s, min weight " << W.minCoeff() << ", max |row sum - 1| " << max_row_sum_error(W)
              << ", reproduction " << error / diag << " diag (bound " << reproduction_bound(cage, resolution) / diag
              << ")\n";
    EXPECT_GE(W.minCoeff(), -1e-9);
    EXPECT_LT(max_row_sum_error(W), 1e-6);
    EXPECT_LE(error, reproduction_bound(cage, resolution));
    // O(h): doubling the resolution should about halve the error; ask for a clear decrease.
    EXPECT_LT(error, 0.75 * previous);
    previous = error;
  }
  // Locality. MVC weights reach every cage vertex the point "sees" through space; harmonic ones
  // decay through the cage's interior. On this (mostly convex) cage the share of weights above
  // 0.01 is about equal for both once the grid resolves the weights (HC 0.242 at resolution 32,
  // 0.264 at 64, MVC 0.261), but small weights are far rarer: above 1e-3, HC 0.85-0.89 vs MVC 0.97.
  const Eigen::MatrixXd M = mean_value_coordinates(mesh.V, cage);
  std::cout << "[ harmonic ] critter share |w| > 0.01: HC " << share_above(W, 0.01) << ", MVC " << share_above(M, 0.01)
            << "; |w| > 0.001: HC " << share_above(W, 0.001) << ", MVC " << share_above(M, 0.001) << "\n";
  EXPECT_LT(share_above(W, 0.001), share_above(M, 0.001) - 0.05);
}

// The seed hand: fingers make the cage strongly concave, where MVC goes negative and reaches
// across the gaps between fingers and harmonic coordinates stay local.
TEST(HarmonicCoordinates, SeedHand) {
  SEMCAGE_REQUIRE_SEED();
  const Mesh mesh = io::read_mesh(test::seed_path("hand.obj"));
  const Mesh cage = io::read_mesh(test::seed_path("hand_cage.obj"));
  const double diag = bounding_box_diagonal(cage.V);
  constexpr int kResolution = 64;
  HarmonicReport report;
  const Eigen::MatrixXd W = harmonic_coordinates(mesh.V, cage, {.resolution = kResolution}, &report);
  const double error = max_reproduction_error(W, mesh.V, cage);
  const Eigen::MatrixXd M = mean_value_coordinates(mesh.V, cage);
  std::cout << "[ harmonic ] hand resolution " << kResolution << ": grid " << report.nx << " x " << report.ny << " x "
            << report.nz << ", " << report.interior_cells << " unknowns, " << report.iterations << " iterations, solve "
            << report.solve_seconds << " s, min weight " << W.minCoeff() << " (MVC " << M.minCoeff()
            << "), max |row sum - 1| " << max_row_sum_error(W) << ", reproduction " << error / diag
            << " diag; share |w| > 0.01: HC " << share_above(W, 0.01) << ", MVC " << share_above(M, 0.01) << "\n";
  EXPECT_GE(W.minCoeff(), -1e-9);
  EXPECT_LT(M.minCoeff(), -0.01);  // the comparison is with weights that do go negative here
  EXPECT_LT(max_row_sum_error(W), 1e-6);
  EXPECT_LE(error, reproduction_bound(cage, kResolution));
  EXPECT_LT(share_above(W, 0.01), 0.9 * share_above(M, 0.01));
}

TEST(HarmonicCoordinates, RejectsBadInput) {
  const Mesh cage = test::box();
  const MatrixX3d P = MatrixX3d::Zero(1, 3);
  EXPECT_THROW(harmonic_coordinates(P, cage, {.resolution = 3}), std::invalid_argument);
  EXPECT_THROW(harmonic_coordinates(P, cage, {.resolution = -10}), std::invalid_argument);
  try {
    harmonic_coordinates(P, cage, {.resolution = 1000000});
    ADD_FAILURE() << "a 10^18-node grid was accepted";
  } catch (const InputError& e) {  // require_memory: more than the machine has
    EXPECT_NE(std::string(e.what()).find("1000005 x 1000005 x 1000005 nodes"), std::string::npos) << e.what();
  } catch (const std::invalid_argument& e) {  // where the available memory is unknown: past 32-bit indices
    EXPECT_NE(std::string(e.what()).find("1000005 x 1000005 x 1000005 nodes"), std::string::npos) << e.what();
  }
  EXPECT_THROW(harmonic_coordinates(P, Mesh{}, {}), std::invalid_argument);
  Mesh no_faces = cage;
  no_faces.F.resize(0, 3);
  EXPECT_THROW(harmonic_coordinates(P, no_faces, {}), std::invalid_argument);
  Mesh bad_index = cage;
  bad_index.F(3, 1) = 8;
  try {
    harmonic_coordinates(P, bad_index, {});
    ADD_FAILURE() << "face index 8 of an 8-vertex cage was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

// Not a closed cage (check_cage would say so): no crash, and still weights >= 0 summing to 1.
TEST(HarmonicCoordinates, OpenCagesStayFinite) {
  Mesh open_box = test::box();
  open_box.F.conservativeResize(10, 3);  // without the face x = hi
  Mesh triangle;
  triangle.V.resize(3, 3);
  triangle.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  triangle.F.resize(1, 3);
  triangle.F << 0, 1, 2;
  MatrixX3d P(3, 3);
  P << 0.2, 0.2, 0.0, 0.2, 0.2, 0.3, 0.9, -0.5, 0.1;
  for (const Mesh& cage : {open_box, triangle}) {
    const Eigen::MatrixXd W = harmonic_coordinates(P, cage, {.resolution = 12});
    EXPECT_TRUE(W.allFinite());
    EXPECT_GE(W.minCoeff(), -1e-9);
    EXPECT_LT(max_row_sum_error(W), 1e-6);
  }
}

TEST(HarmonicCoordinates, NoPointsGiveAnEmptyMatrix) {
  const Eigen::MatrixXd W = harmonic_coordinates(MatrixX3d(0, 3), test::box(), {.resolution = 8});
  EXPECT_EQ(W.rows(), 0);
  EXPECT_EQ(W.cols(), 8);
}

}  // namespace
}  // namespace semcage
