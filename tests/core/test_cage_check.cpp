#include "semcage/core/cage_check.h"

#include "test_support.h"

namespace semcage {

TEST(CageCheck, ClosedCagesPass) {
  for (const Mesh& cage : {test::box(), test::icosahedron(), test::star_bipyramid()}) {
    const CageReport r = check_cage(cage);
    EXPECT_TRUE(r.ok()) << ::testing::PrintToString(r.problems());
    EXPECT_GT(r.signed_volume, 0.0);
    EXPECT_TRUE(r.problems().empty());
  }
  EXPECT_NEAR(check_cage(test::box(-1, 1)).signed_volume, 8.0, 1e-12);
}

TEST(CageCheck, MissingFaceIsNotClosed) {
  Mesh cage = test::box();
  Mesh open = cage;
  open.F.conservativeResize(11, 3);
  const CageReport r = check_cage(open);
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.boundary_edges.size(), 3u);
  EXPECT_FALSE(r.ok());
  ASSERT_FALSE(r.problems().empty());
  EXPECT_NE(r.problems()[0].find("not closed"), std::string::npos);
}

TEST(CageCheck, FlippedFaceIsInconsistent) {
  Mesh cage = test::icosahedron();
  std::swap(cage.F(3, 1), cage.F(3, 2));
  const CageReport r = check_cage(cage);
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.misoriented_edges.size(), 3u);
  EXPECT_FALSE(r.oriented());
}

TEST(CageCheck, InsideOutIsReported) {
  Mesh cage = test::box();
  cage.F.col(1).swap(cage.F.col(2));
  const CageReport r = check_cage(cage);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.inside_out());
  ASSERT_EQ(r.problems().size(), 1u);
}

TEST(CageCheck, DegenerateAndUnreferenced) {
  Mesh cage = test::box();
  cage.V.conservativeResize(9, 3);
  cage.V.row(8) << 5, 5, 5;
  cage.F(0, 1) = cage.F(0, 0);
  const CageReport r = check_cage(cage);
  ASSERT_EQ(r.degenerate_faces.size(), 1u);
  EXPECT_EQ(r.degenerate_faces[0], 0);
  ASSERT_EQ(r.unreferenced_vertices.size(), 1u);
  EXPECT_EQ(r.unreferenced_vertices[0], 8);
}

TEST(CageCheck, TwoBoxesTouchingAtAVertexAreNotManifold) {
  const Mesh a = test::box(0, 1);
  Mesh b = test::box(1, 2);
  // Share vertex 7 of a (1,1,1) with vertex 0 of b (1,1,1).
  Mesh both;
  both.V.resize(15, 3);
  both.V.topRows(8) = a.V;
  both.V.bottomRows(7) = b.V.bottomRows(7);
  both.F.resize(24, 3);
  both.F.topRows(12) = a.F;
  for (int f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = b.F(f, k);
      both.F(12 + f, k) = v == 0 ? 7 : v + 7;
    }
  const CageReport r = check_cage(both);
  EXPECT_TRUE(r.closed());
  ASSERT_EQ(r.nonmanifold_vertices.size(), 1u);
  EXPECT_EQ(r.nonmanifold_vertices[0], 7);
}

TEST(CageCheck, EdgeSharedByThreeFaces) {
  Mesh cage = test::box();
  cage.V.conservativeResize(9, 3);
  cage.V.row(8) << 0, 0, 3;
  cage.F.conservativeResize(13, 3);
  cage.F.row(12) << 0, 1, 8;  // a fin on edge 0-1
  const CageReport r = check_cage(cage);
  EXPECT_FALSE(r.manifold());
  ASSERT_EQ(r.nonmanifold_edges.size(), 1u);
  EXPECT_EQ(r.nonmanifold_edges[0], (Edge{0, 1}));
}

TEST(CageCheck, WindingNumbersInsideOutside) {
  const Mesh cage = test::star_bipyramid();
  MatrixX3d P(4, 3);
  P << 0, 0, 0,   // centre
      0.5, 0, 0,  // inside the first spike (vertex 0 at radius 1, angle 0)
      0, 0, 2,    // above the apex
      0.5 * std::cos(3.14159265 / 5), 0.5 * std::sin(3.14159265 / 5), 0;  // in a notch of the star
  const Eigen::VectorXd w = winding_numbers(P, cage);
  EXPECT_NEAR(w(0), 1.0, 1e-9);
  EXPECT_NEAR(w(1), 1.0, 1e-9);
  EXPECT_NEAR(w(2), 0.0, 1e-9);
  EXPECT_NEAR(w(3), 0.0, 1e-9);
  const EnclosureReport e = check_enclosure(P, cage);
  EXPECT_EQ(e.outside, (std::vector<int>{2, 3}));
}

TEST(CageCheck, EnclosureOfInsideOutCageUsesMagnitude) {
  Mesh cage = test::box();
  cage.F.col(1).swap(cage.F.col(2));
  MatrixX3d P(2, 3);
  P << 0.2, 0.1, 0, 3, 0, 0;
  const EnclosureReport e = check_enclosure(P, cage);
  EXPECT_NEAR(e.winding(0), 1.0, 1e-9);
  EXPECT_EQ(e.outside, (std::vector<int>{1}));
}

}  // namespace semcage
