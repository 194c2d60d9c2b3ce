#include "semcage/core/green_coordinates.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "semcage/core/cage_check.h"
#include "semcage/core/mean_value_coordinates.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// An irregular, non-convex closed cage: the icosahedron with its vertices pushed in and out at
/// random (still star-shaped about the origin, so closed and outward).
Mesh bumpy_icosahedron(unsigned seed) {
  Mesh m = test::icosahedron(1.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.55, 1.35);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) *= u(rng);
  m.V.col(1) *= 0.7;
  return m;
}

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
          {"bumpy icosahedron", bumpy_icosahedron(3)},
          {"torus", test::torus(12, 6)}};
}

MatrixX3d outward_normals(const Mesh& cage) {
  MatrixX3d N(cage.num_faces(), 3);
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
    N.row(f) = (b - a).cross(c - a).normalized();
  }
  return N;
}

/// max_i |phi_i C + psi_i N - P_i| / diag(cage).
double reproduction_error(const GreenCoordinates& g, const MatrixX3d& P, const Mesh& cage) {
  const MatrixX3d R = g.phi * cage.V + g.psi * outward_normals(cage);
  return P.rows() == 0 ? 0.0 : (R - P).rowwise().norm().maxCoeff() / bounding_box_diagonal(cage.V);
}

double row_sum_error(const GreenCoordinates& g) {
  return g.phi.rows() == 0 ? 0.0 : (g.phi.rowwise().sum().array() - 1.0).abs().maxCoeff();
}

// ------------------------------------------------------------------------------------------------
// Brute-force quadrature of the defining integrals (§3 of the paper), independent of both closed
// forms: ψ_t = 1/(4π) ∫_t dσ/|ξ-η|, φ_k(t) = 1/(4π) ∫_t Γ_k(ξ) n·(ξ-η)/|ξ-η|³ dσ. The triangle is
// mapped from the unit square (Duffy: ξ = p0 + u (p1 - p0) + u v (p2 - p1), dσ = 2A u du dv) and
// integrated with composite 4-point Gauss-Legendre on panels x panels cells.

struct FaceIntegrals {
  double psi = 0.0;
  double phi[3] = {0.0, 0.0, 0.0};
};

FaceIntegrals quadrature(const Eigen::Vector3d& eta, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, int panels) {
  static const double x[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const Eigen::Vector3d cross = (p1 - p0).cross(p2 - p0);
  const double twice_area = cross.norm();
  const Eigen::Vector3d n = cross / twice_area;
  FaceIntegrals out;
  const double hcell = 1.0 / panels;
  for (int i = 0; i < panels; ++i)
    for (int qi = 0; qi < 4; ++qi) {
      const double u = (i + 0.5 * (x[qi] + 1.0)) * hcell, wu = 0.5 * w[qi] * hcell;
      for (int j = 0; j < panels; ++j)
        for (int qj = 0; qj < 4; ++qj) {
          const double v = (j + 0.5 * (x[qj] + 1.0)) * hcell, wv = 0.5 * w[qj] * hcell;
          const Eigen::Vector3d xi = p0 + u * (p1 - p0) + u * v * (p2 - p1);
          const double weight = wu * wv * twice_area * u;
          const Eigen::Vector3d d = xi - eta;
          const double r = d.norm();
          const double b[3] = {1.0 - u, u * (1.0 - v), u * v};  // barycentric of xi
          out.psi += weight / r;
          const double k = weight * n.dot(d) / (r * r * r);
          for (int c = 0; c < 3; ++c) out.phi[c] += b[c] * k;
        }
    }
  out.psi /= 4.0 * kPi;
  for (double& p : out.phi) p /= 4.0 * kPi;
  return out;
}

GreenCoordinates quadrature_coordinates(const MatrixX3d& P, const Mesh& cage, int panels) {
  GreenCoordinates g;
  g.phi.setZero(P.rows(), cage.num_vertices());
  g.psi.setZero(P.rows(), cage.num_faces());
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
      const FaceIntegrals q =
          quadrature(P.row(i).transpose(), cage.V.row(cage.F(f, 0)).transpose(), cage.V.row(cage.F(f, 1)).transpose(),
                     cage.V.row(cage.F(f, 2)).transpose(), panels);
      g.psi(i, f) = q.psi;
      for (int c = 0; c < 3; ++c) g.phi(i, cage.F(f, c)) += q.phi[c];
    }
  return g;
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

MatrixX3d transform(const MatrixX3d& X, const Eigen::Matrix3d& A, const Eigen::RowVector3d& b) {
  return (X * A.transpose()).rowwise() + b;
}

}  // namespace

TEST(GreenCoordinates, MatchBruteForceQuadratureOfTheDefiningIntegrals) {
  // Points well away from the faces, where 32x32 panels of 4x4 Gauss points converge to ~1e-12.
  for (const auto& [name, cage] :
       {NamedCage{"box", test::box()}, NamedCage{"bumpy icosahedron", bumpy_icosahedron(3)}}) {
    MatrixX3d P(4, 3);
    P << 0.0, 0.0, 0.0, 0.3, -0.2, 0.1, -0.35, 0.25, 0.3, 0.1, 0.3, -0.2;
    if (std::string(name) != "box") P *= 0.5;
    const GreenCoordinates q = quadrature_coordinates(P, cage, 32);
    const GreenCoordinates g = green_coordinates(P, cage), r = green_coordinates_reference(P, cage);
    EXPECT_LT((g.phi - q.phi).cwiseAbs().maxCoeff(), 1e-9) << name;
    EXPECT_LT((g.psi - q.psi).cwiseAbs().maxCoeff(), 1e-9) << name;
    EXPECT_LT((r.phi - q.phi).cwiseAbs().maxCoeff(), 1e-9) << name << ": the paper's algorithm";
    EXPECT_LT((r.psi - q.psi).cwiseAbs().maxCoeff(), 1e-9) << name << ": the paper's algorithm";
    EXPECT_LT(reproduction_error(q, P, cage), 1e-9) << name << ": the quadrature itself reproduces";
  }
}

TEST(GreenCoordinates, ReproduceInteriorPointsAndPhiRowsSumToOne) {
  for (const auto& [name, cage] : cages()) {
    ASSERT_GT(check_cage(cage).signed_volume, 0.0) << name << " must face outward";
    const MatrixX3d P = test::points_inside(cage, 1500, 5, 8);
    ASSERT_GT(P.rows(), 500) << name;
    const GreenCoordinates g = green_coordinates(P, cage);
    ASSERT_EQ(g.phi.rows(), P.rows());
    ASSERT_EQ(g.phi.cols(), cage.num_vertices());
    ASSERT_EQ(g.psi.cols(), cage.num_faces());
    ASSERT_TRUE(g.phi.allFinite() && g.psi.allFinite()) << name;
    EXPECT_LT(row_sum_error(g), 1e-12) << name << ": constant precision";
    EXPECT_LT(reproduction_error(g, P, cage), 1e-12) << name << ": linear precision";
    EXPECT_GT(g.psi.minCoeff(), 0.0) << name << ": the single layer is positive";
    // green_deform with the rest cage is the same reproduction, stretch factors 1.
    const MatrixX3d R = green_deform(g, cage, cage.V);
    EXPECT_LT((R - P).rowwise().norm().maxCoeff(), 1e-9 * bounding_box_diagonal(cage.V)) << name;
  }
}

TEST(GreenCoordinates, AgreeWithThePapersAlgorithm) {
  // The closed form here and Algorithm 1 (GCTriInt) are different formulas for the same integrals.
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = test::points_inside(cage, 300, 9, 8);
    const GreenCoordinates g = green_coordinates(P, cage), r = green_coordinates_reference(P, cage);
    EXPECT_LT((g.phi - r.phi).cwiseAbs().maxCoeff(), 1e-9) << name;
    EXPECT_LT((g.psi - r.psi).cwiseAbs().maxCoeff(), 1e-9) << name;
    EXPECT_LT(reproduction_error(r, P, cage), 1e-9) << name << ": the reference reproduces too";
  }
}

TEST(GreenCoordinates, StayAccurateNearFacePlanes) {
  // Points above and below face centres (the foot inside the face), and on the planes of faces
  // beside their edges (the foot outside the face: the case where Algorithm 1's 3x3 solve
  // degenerates), at heights from 1e-2 down to 1e-15 of the diagonal. Only inner-side points and
  // the points inside the cage are checked for reproduction; all must be finite.
  for (const auto& [name, cage] : cages()) {
    const double diag = bounding_box_diagonal(cage.V);
    std::vector<Eigen::RowVector3d> pts;
    for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
      const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
      const Eigen::RowVector3d n = (b - a).cross(c - a).normalized();
      const Eigen::RowVector3d centre = (a + b + c) / 3.0;
      for (double e = 1e-2; e > 1e-15; e *= 0.1) {
        pts.push_back(centre - e * diag * n);                                      // inside, just under the face
        pts.push_back(0.5 * (a + b) + 0.05 * (0.5 * (a + b) - c) - e * diag * n);  // beside the face, in its plane
      }
      pts.push_back(centre);  // on the face: the limit from inside
    }
    MatrixX3d P(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i];
    const GreenCoordinates g = green_coordinates(P, cage);
    ASSERT_TRUE(g.phi.allFinite() && g.psi.allFinite()) << name;
    const Eigen::VectorXd w = winding_numbers(P, cage);
    std::vector<Eigen::Index> inside;
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      if (w(i) > 0.49) inside.push_back(i);  // 0.5 on the faces themselves
    ASSERT_GT(inside.size(), static_cast<std::size_t>(cage.num_faces()) * 10) << name;
    double worst = 0.0, worst_sum = 0.0;
    const MatrixX3d R = g.phi * cage.V + g.psi * outward_normals(cage);
    for (Eigen::Index i : inside) {
      worst = std::max(worst, (R.row(i) - P.row(i)).norm() / diag);
      worst_sum = std::max(worst_sum, std::abs(g.phi.row(i).sum() - 1.0));
    }
    EXPECT_LT(worst, 1e-11) << name;
    EXPECT_LT(worst_sum, 1e-12) << name;
  }
  // Why the closed form: 1e-12 of the diagonal under a face centre, the paper's Algorithm 1 drops
  // the face's term (|w| below its ε) and its phi row sums to about 1/2.
  const Mesh cage = test::icosahedron();
  const Eigen::RowVector3d a = cage.V.row(cage.F(0, 0)), b = cage.V.row(cage.F(0, 1)), c = cage.V.row(cage.F(0, 2));
  MatrixX3d P(1, 3);
  P.row(0) = (a + b + c) / 3.0 - 1e-12 * bounding_box_diagonal(cage.V) * (b - a).cross(c - a).normalized();
  EXPECT_LT(row_sum_error(green_coordinates(P, cage)), 1e-12);
  EXPECT_GT(row_sum_error(green_coordinates_reference(P, cage)), 0.1);
}

// On a cage edge or vertex the closed form breaks down (atan2(0, +-0)); such points are
// evaluated a hair inside (1e-7 of the diagonal) and so reproduced to that distance, by every
// kernel. Before, a mesh vertex at a cube's corner came back at 1/8 of its place, one on an edge
// at 1/4 or 1/2; at rest the mesh was not the mesh.
TEST(GreenCoordinates, ReproducePointsOnCageEdgesAndVertices) {
  for (const auto& [name, cage] : cages()) {
    MatrixX3d P(cage.num_vertices() + 2 * cage.num_faces(), 3);
    P.topRows(cage.num_vertices()) = cage.V;
    for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
      P.row(cage.num_vertices() + 2 * f) = 0.3 * cage.V.row(cage.F(f, 0)) + 0.7 * cage.V.row(cage.F(f, 1));
      P.row(cage.num_vertices() + 2 * f + 1) = 0.5 * cage.V.row(cage.F(f, 1)) + 0.5 * cage.V.row(cage.F(f, 2));
    }
    const double diag = bounding_box_diagonal(cage.V);
    for (const GreenKernel kernel : {GreenKernel::reference, GreenKernel::automatic}) {
      GreenOptions o;
      o.kernel = kernel;
      const GreenCoordinates g = green_coordinates(P, cage, o);
      ASSERT_TRUE(g.phi.allFinite() && g.psi.allFinite()) << name;
      const MatrixX3d R = g.phi * cage.V + g.psi * outward_normals(cage) - P;
      EXPECT_LT(R.rowwise().norm().maxCoeff(), 3e-7 * diag) << name;
      EXPECT_LT((g.phi.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-5) << name;
      // ... and they follow the cage: a translation of it moves them by as much.
      const Eigen::RowVector3d t(0.3, -0.2, 0.1);
      const MatrixX3d moved = g.phi * (cage.V.rowwise() + t) + g.psi * outward_normals(cage);
      EXPECT_LT(((moved - P).rowwise() - t).rowwise().norm().maxCoeff(), 3e-7 * diag) << name;
    }
  }
}

TEST(GreenCoordinates, ExactlyInvariantToSimilarities) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = test::points_inside(cage, 400, 13, 8);
    const GreenCoordinates g = green_coordinates(P, cage);
    for (int trial = 0; trial < 3; ++trial) {
      const double scale = std::exp(u(rng));
      const Eigen::Matrix3d A = scale * random_rotation(rng);
      const Eigen::RowVector3d b(u(rng), u(rng), u(rng));
      const MatrixX3d moved = green_deform(g, cage, transform(cage.V, A, b));
      const double err = (moved - transform(P, A, b)).rowwise().norm().maxCoeff();
      EXPECT_LT(err, 1e-9 * scale * bounding_box_diagonal(cage.V)) << name << " scale " << scale;
    }
  }
}

TEST(GreenCoordinates, DoNotFollowAGeneralAffineMap) {
  // Green coordinates are not affine invariant: under a shear or an anisotropic scale of the cage
  // the interior deforms quasi-conformally, not by the same affine map (which is what MVC gives).
  // So the result must differ from A P + b by a clear margin, while MVC reproduces it.
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = test::points_inside(cage, 300, 17, 8);
    const GreenCoordinates g = green_coordinates(P, cage);
    Eigen::Matrix3d A;
    A << 2.0, 0.3, 0.0, 0.0, 1.0, 0.4, 0.1, 0.0, 0.6;
    const Eigen::RowVector3d b(0.5, -1.0, 2.0);
    const double diag = bounding_box_diagonal(cage.V);
    const double green =
        (green_deform(g, cage, transform(cage.V, A, b)) - transform(P, A, b)).rowwise().norm().maxCoeff();
    const double mvc =
        (mean_value_coordinates(P, cage) * transform(cage.V, A, b) - transform(P, A, b)).rowwise().norm().maxCoeff();
    EXPECT_GT(green, 1e-3 * diag) << name;
    EXPECT_LT(mvc, 1e-9 * diag) << name;
  }
}

TEST(GreenCoordinates, StretchingTheCageIsCloserToConformalThanMvc) {
  // Stretch a cage by 2 along x and look at the deformation's Jacobian (central differences) at
  // interior points: MVC gives the stretch itself, singular values (2, 1, 1), ratio 2; Green
  // coordinates give a quasi-conformal map, whose singular value ratio must be smaller.
  for (const auto& [name, cage] : {NamedCage{"box", test::box()}, NamedCage{"icosahedron", test::icosahedron()},
                                   NamedCage{"bumpy icosahedron", bumpy_icosahedron(3)}}) {
    MatrixX3d deformed = cage.V;
    deformed.col(0) *= 2.0;
    const Eigen::RowVector3d centres[2] = {Eigen::RowVector3d(0.0, 0.0, 0.0), Eigen::RowVector3d(0.15, -0.1, 0.05)};
    const double h = 1e-4;
    for (const Eigen::RowVector3d& c : centres) {
      MatrixX3d X(7, 3);
      X.row(0) = c;
      for (int k = 0; k < 3; ++k) {
        X.row(1 + 2 * k) = c + h * Eigen::RowVector3d::Unit(k);
        X.row(2 + 2 * k) = c - h * Eigen::RowVector3d::Unit(k);
      }
      const MatrixX3d Y = green_deform(green_coordinates(X, cage), cage, deformed);
      Eigen::Matrix3d J;
      for (int k = 0; k < 3; ++k) J.col(k) = (Y.row(1 + 2 * k) - Y.row(2 + 2 * k)).transpose() / (2.0 * h);
      const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(J).singularValues();
      EXPECT_LT(sv(0) / sv(2), 1.9) << name << " at " << c;
      EXPECT_GT(sv(2), 0.0) << name;
    }
  }
}

TEST(GreenCoordinates, StretchFactors) {
  const Mesh cage = test::icosahedron();
  std::mt19937 rng(2);
  const Eigen::Matrix3d Q = random_rotation(rng);
  EXPECT_LT(
      (green_stretch_factors(cage, transform(cage.V, Q, Eigen::RowVector3d(1, 2, 3))).array() - 1.0).abs().maxCoeff(),
      1e-12);
  EXPECT_LT((green_stretch_factors(cage, 2.5 * cage.V).array() - 2.5).abs().maxCoeff(), 1e-12);
  // One right triangle stretched by 2 along a leg: singular values (2, 1), s = sqrt((4 + 1) / 2).
  Mesh t;
  t.V.resize(3, 3);
  t.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  t.F.resize(1, 3);
  t.F << 0, 1, 2;
  MatrixX3d d = t.V;
  d.col(0) *= 2.0;
  EXPECT_NEAR(green_stretch_factors(t, d)(0), std::sqrt(2.5), 1e-14);
}

TEST(GreenCoordinates, OutsidePointsAreNotReproduced) {
  // The documented limit: outside the cage, phi rows sum to about 0 and the point is lost.
  const Mesh cage = test::box();
  MatrixX3d P(3, 3);
  P << 3.0, 0.0, 0.0, 0.0, -2.5, 1.0, 5.0, 5.0, 5.0;
  const GreenCoordinates g = green_coordinates(P, cage);
  ASSERT_TRUE(g.phi.allFinite() && g.psi.allFinite());
  EXPECT_LT(g.phi.rowwise().sum().cwiseAbs().maxCoeff(), 1e-12);
  const MatrixX3d R = g.phi * cage.V + g.psi * outward_normals(cage);
  EXPECT_LT(R.rowwise().norm().maxCoeff(), 1e-12);  // Green's identity outside: 0
}

TEST(GreenCoordinates, InsideOutCageNegatesPhi) {
  // The documented sign convention: faces must point outward (check_cage's signed volume > 0).
  const Mesh cage = bumpy_icosahedron(3);
  Mesh reversed = cage;
  reversed.F.col(1).swap(reversed.F.col(2));
  ASSERT_TRUE(check_cage(reversed).inside_out());
  const MatrixX3d P = test::points_inside(cage, 100, 31, 8);
  const GreenCoordinates g = green_coordinates(P, cage), r = green_coordinates(P, reversed);
  EXPECT_LT((g.phi + r.phi).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((g.psi - r.psi).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((r.phi.rowwise().sum().array() + 1.0).abs().maxCoeff(), 1e-12);
}

TEST(GreenCoordinates, ThreadCountDoesNotChangeTheResult) {
  const Mesh cage = test::torus(16, 8);
  const MatrixX3d P = test::points_inside(cage, 600, 23, 8);
  const GreenCoordinates one = green_coordinates(P, cage, 1), four = green_coordinates(P, cage, 4);
  EXPECT_EQ(one.phi, four.phi);
  EXPECT_EQ(one.psi, four.psi);
}

TEST(GreenCoordinates, BadInputIsReported) {
  Mesh cage = test::box();
  const MatrixX3d P = MatrixX3d::Zero(1, 3);
  const GreenCoordinates g = green_coordinates(P, cage);
  try {
    green_deform(g, cage, cage.V.topRows(7));
    ADD_FAILURE() << "a 7-vertex deformed cage for an 8-vertex rest cage was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "green_deform: deformed cage has 7 vertices, the rest cage 8");
  }
  EXPECT_THROW(green_face_terms(cage, cage.V.topRows(7)), std::invalid_argument);
  EXPECT_THROW(green_stretch_factors(cage, cage.V.topRows(7)), std::invalid_argument);
  Mesh other = test::icosahedron();
  EXPECT_THROW(green_deform(g, other, other.V), std::invalid_argument);
  cage.F(3, 1) = 8;
  EXPECT_THROW(green_coordinates(P, cage), std::invalid_argument);
  EXPECT_THROW(green_coordinates_reference(P, cage), std::invalid_argument);
  EXPECT_THROW(green_face_terms(cage, cage.V), std::invalid_argument);
  const GreenCoordinates empty = green_coordinates(MatrixX3d(0, 3), test::box());
  EXPECT_EQ(empty.phi.rows(), 0);
  EXPECT_EQ(green_deform(empty, test::box(), test::box().V).rows(), 0);
}

namespace {

/// Reproduction of a model's vertices that its cage encloses; reports the figures.
void expect_model_reproduced(const std::string& name, const Mesh& mesh, const Mesh& cage) {
  ASSERT_GT(check_cage(cage).signed_volume, 0.0) << name;
  const EnclosureReport e = check_enclosure(mesh.V, cage);
  std::vector<Eigen::Index> inside;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    if (e.winding(i) >= 0.5) inside.push_back(i);
  MatrixX3d P(static_cast<Eigen::Index>(inside.size()), 3);
  for (std::size_t i = 0; i < inside.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = mesh.V.row(inside[i]);
  const GreenCoordinates g = green_coordinates(P, cage);
  ASSERT_TRUE(g.phi.allFinite() && g.psi.allFinite()) << name;
  const double diag = bounding_box_diagonal(cage.V);
  const MatrixX3d R = green_deform(g, cage, cage.V);
  const double err = P.rows() ? (R - P).rowwise().norm().maxCoeff() / diag : 0.0;
  std::cout << "[ green    ] " << name << ": " << P.rows() << " of " << mesh.V.rows()
            << " vertices inside the cage, max reproduction error / cage diagonal " << err << ", max |row sum - 1| "
            << row_sum_error(g) << "\n";
  if (!e.outside.empty())
    std::cout << "[ green    ] " << name << ": " << e.outside.size()
              << " vertices outside the cage left out (Green coordinates do not reproduce them)\n";
  EXPECT_GT(P.rows(), 0.99 * static_cast<double>(mesh.V.rows())) << name;
  EXPECT_LT(err, 1e-9) << name;
  EXPECT_LT(row_sum_error(g), 1e-12) << name;
}

}  // namespace

TEST(GreenCoordinates, SampleCritterReproducesItsRestPose) {
  const Mesh mesh = io::read_mesh(std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off");
  const Mesh cage = io::read_mesh(std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off");
  expect_model_reproduced("critter", mesh, cage);
}

TEST(GreenCoordinates, SeedModelsReproduceTheirRestPose) {
  SEMCAGE_REQUIRE_SEED();
  for (const char* model : {"hand", "bob", "teapot"}) {
    const Mesh mesh = io::read_mesh(test::seed_path(std::string(model) + ".obj"));
    const Mesh cage = io::read_mesh(test::seed_path(std::string(model) + "_cage.obj"));
    expect_model_reproduced(model, mesh, cage);
  }
}

}  // namespace semcage

// ------------------------------------------------------------------------------------------------
// The blocked kernels (GreenKernel): every one this CPU has against the scalar path.

namespace semcage {
namespace {

std::vector<GreenKernel> blocked_kernels() {
  std::vector<GreenKernel> k;
  for (GreenKernel kernel : {GreenKernel::portable, GreenKernel::avx2, GreenKernel::avx512})
    if (green_kernel_available(kernel)) k.push_back(kernel);
  return k;
}

GreenCoordinates with_kernel(const MatrixX3d& P, const Mesh& cage, GreenKernel kernel, unsigned threads = 1) {
  GreenOptions options;
  options.kernel = kernel;
  options.threads = threads;
  return green_coordinates(P, cage, options);
}

/// max over rows of max_j |a_ij - b_ij| / max_j |b_ij| (rows of b that are all 0 compare absolutely).
double row_relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const double scale = std::max(b.row(i).cwiseAbs().maxCoeff(), 1e-300);
    const double d = (a.row(i) - b.row(i)).cwiseAbs().maxCoeff() / scale;
    worst = std::isnan(d) ? INFINITY : std::max(worst, d);
  }
  return worst;
}

/// Points that exercise every case: random inside, under and beside faces at heights from 1e-2
/// to 1e-16 of the diagonal, on faces, near and on edges and vertices, outside, and a count that
/// is not a multiple of any block size.
MatrixX3d hard_points(const Mesh& cage, unsigned seed) {
  const double diag = bounding_box_diagonal(cage.V);
  std::vector<Eigen::RowVector3d> pts;
  const MatrixX3d inside = test::points_inside(cage, 203, seed, 8);
  for (Eigen::Index i = 0; i < inside.rows(); ++i) pts.push_back(inside.row(i));
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::RowVector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).normalized();
    const Eigen::RowVector3d centre = (a + b + c) / 3.0, beside = 0.5 * (a + b) + 0.05 * (0.5 * (a + b) - c);
    for (double e = 1e-2; e > 1e-16; e *= 0.1) {
      pts.push_back(centre - e * diag * n);
      pts.push_back(centre + e * diag * n);
      pts.push_back(beside - e * diag * n);
      pts.push_back(0.5 * (a + b) - e * diag * (n + (c - 0.5 * (a + b)).normalized()));  // near the edge
      pts.push_back(a + e * diag * (centre - a).normalized());                           // near the vertex
    }
    pts.push_back(centre);
    pts.push_back(0.3 * a + 0.7 * b);        // on the edge
    pts.push_back(a);                        // on the vertex
    pts.push_back(centre + 0.5 * diag * n);  // outside
  }
  MatrixX3d P(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i];
  return P;
}

/// The distance from x to the nearest cage edge (segment).
double distance_to_edges(const Mesh& cage, const Eigen::RowVector3d& x) {
  double best = INFINITY;
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d a = cage.V.row(cage.F(f, k)), b = cage.V.row(cage.F(f, (k + 1) % 3));
      const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (x - a - t * (b - a)).norm());
    }
  return best;
}

}  // namespace

TEST(GreenKernels, AutomaticIsTheBestKernelOfThisCpu) {
  EXPECT_TRUE(green_kernel_available(GreenKernel::reference));
  EXPECT_TRUE(green_kernel_available(GreenKernel::portable));
  EXPECT_TRUE(green_kernel_available(green_best_kernel()));
  EXPECT_NE(green_best_kernel(), GreenKernel::automatic);
  std::cout << "[ green    ] best kernel on this CPU: " << green_kernel_name(green_best_kernel()) << "\n";
}

TEST(GreenKernels, AgreeWithTheScalarPath) {
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = hard_points(cage, 41);
    const GreenCoordinates r = with_kernel(P, cage, GreenKernel::reference);
    for (GreenKernel kernel : blocked_kernels()) {
      const GreenCoordinates g = with_kernel(P, cage, kernel);
      ASSERT_TRUE(g.phi.allFinite() && g.psi.allFinite()) << name << " " << green_kernel_name(kernel);
      const double phi = row_relative_difference(g.phi, r.phi), psi = row_relative_difference(g.psi, r.psi);
      std::cout << "[ green    ] " << name << ", " << green_kernel_name(kernel)
                << ": max difference from the scalar path / row max: phi " << phi << ", psi " << psi << "\n";
      EXPECT_LT(phi, 1e-12) << name << " " << green_kernel_name(kernel);
      EXPECT_LT(psi, 1e-12) << name << " " << green_kernel_name(kernel);
    }
  }
}

TEST(GreenKernels, ReproduceInteriorPointsAndNearFacePoints) {
  for (const auto& [name, cage] : cages()) {
    const MatrixX3d P = hard_points(cage, 43);
    const Eigen::VectorXd w = winding_numbers(P, cage);
    std::vector<Eigen::Index> inside;
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      if (w(i) > 0.5 + 1e-9 && distance_to_edges(cage, P.row(i)) > 1e-6 * bounding_box_diagonal(cage.V))
        inside.push_back(i);  // inside (under faces too), not on an edge or vertex, where it is not reproduced
    MatrixX3d Q(static_cast<Eigen::Index>(inside.size()), 3);
    for (std::size_t i = 0; i < inside.size(); ++i) Q.row(static_cast<Eigen::Index>(i)) = P.row(inside[i]);
    // Near edges (1e-6 to 1e-2 of the diagonal) the closed form itself loses a few digits, on every
    // path: each kernel must be as accurate as the scalar path, and within 1e-11 anyway.
    const GreenCoordinates r = with_kernel(Q, cage, GreenKernel::reference);
    const double r_sum = row_sum_error(r), r_rep = reproduction_error(r, Q, cage);
    EXPECT_LT(r_sum, 1e-11) << name;
    EXPECT_LT(r_rep, 1e-11) << name;
    for (GreenKernel kernel : blocked_kernels()) {
      const GreenCoordinates g = with_kernel(Q, cage, kernel, 2);
      const double sum = row_sum_error(g), rep = reproduction_error(g, Q, cage);
      std::cout << "[ green    ] " << name << ", " << green_kernel_name(kernel) << ": row sums within " << sum
                << " of 1 (scalar path " << r_sum << "), reproduction " << rep << " (" << r_rep << ")\n";
      EXPECT_LE(sum, std::max(1e-12, 1.5 * r_sum)) << name << " " << green_kernel_name(kernel);
      EXPECT_LE(rep, std::max(1e-12, 1.5 * r_rep)) << name << " " << green_kernel_name(kernel);
      EXPECT_GT(g.psi.minCoeff(), 0.0) << name << " " << green_kernel_name(kernel);
    }
  }
}

TEST(GreenKernels, ThreadCountAndBlockDoNotChangeTheResult) {
  const Mesh cage = test::torus(16, 8);
  const MatrixX3d P = test::points_inside(cage, 601, 29, 8);
  for (GreenKernel kernel : blocked_kernels()) {
    const GreenCoordinates one = with_kernel(P, cage, kernel, 1), four = with_kernel(P, cage, kernel, 4);
    EXPECT_EQ(one.phi, four.phi) << green_kernel_name(kernel);
    EXPECT_EQ(one.psi, four.psi) << green_kernel_name(kernel);
    // A point's coordinates do not depend on its place in a block.
    const GreenCoordinates shifted = with_kernel(P.bottomRows(P.rows() - 3), cage, kernel, 1);
    EXPECT_EQ(shifted.phi, one.phi.bottomRows(P.rows() - 3)) << green_kernel_name(kernel);
    EXPECT_EQ(shifted.psi, one.psi.bottomRows(P.rows() - 3)) << green_kernel_name(kernel);
  }
}

TEST(GreenKernels, NonFiniteAndDegenerateInput) {
  // A zero-area triangle in the cage (a box with one face collapsed onto an edge is not closed, so
  // take the box and add a degenerate triangle on one of its edges) gets a psi column of 0;
  // a point with a NaN coordinate gets NaN, as on the scalar path, and does not disturb its block.
  Mesh cage = test::box();
  cage.F.conservativeResize(cage.F.rows() + 1, 3);
  cage.F.row(cage.F.rows() - 1) << 0, 1, 1;
  MatrixX3d P = test::points_inside(test::box(), 20, 5, 4);
  P(3, 1) = std::numeric_limits<double>::quiet_NaN();
  const GreenCoordinates r = with_kernel(P, cage, GreenKernel::reference);
  for (GreenKernel kernel : blocked_kernels()) {
    const GreenCoordinates g = with_kernel(P, cage, kernel);
    EXPECT_TRUE((g.psi.col(cage.F.rows() - 1).array() == 0.0).all()) << green_kernel_name(kernel);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (i == 3) {
        EXPECT_FALSE(g.phi.row(i).allFinite()) << green_kernel_name(kernel);
        continue;
      }
      EXPECT_LT((g.phi.row(i) - r.phi.row(i)).cwiseAbs().maxCoeff(), 1e-13)
          << green_kernel_name(kernel) << " row " << i;
      EXPECT_LT((g.psi.row(i) - r.psi.row(i)).cwiseAbs().maxCoeff(), 1e-13)
          << green_kernel_name(kernel) << " row " << i;
    }
  }
}

}  // namespace semcage
