#include "semcage/core/edit_session.h"

#include <Eigen/Geometry>

#include "semcage/core/error.h"
#include "test_support.h"

namespace semcage {
namespace {

/// An icosphere-like mesh (icosahedron, radius 0.6) in a box cage, with parts for the upper and
/// lower halves and two parts both tagged "Cap".
struct Fixture {
  Mesh mesh = test::icosahedron(0.6);
  Mesh cage = test::box();
  Weights W = mean_value_coordinates(mesh.V, cage);
  PartHierarchy parts;
  Fixture() {
    std::vector<Annotation> a(4);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
      const double y = (mesh.V(mesh.F(f, 0), 1) + mesh.V(mesh.F(f, 1), 1) + mesh.V(mesh.F(f, 2), 1)) / 3;
      a[y > 0 ? 0 : 1].triangles.push_back(static_cast<int>(f));
    }
    a[0].tag = "Upper";
    a[1].tag = "Lower";
    a[2].tag = "Cap";
    a[2].triangles = {a[0].triangles[0]};
    a[3].tag = "Cap";
    a[3].triangles = {a[1].triangles[0]};
    parts = build_part_hierarchy(a, mesh, "ball", "ball.triant");
  }
  EditSession session() const { return EditSession(mesh, cage, W, parts); }
};

std::string error_of(EditSession& s, const std::string& command) {
  try {
    s.apply(parse_command(command), "edit.script", 4);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(EditSession, StartsAtRestWithTheAutomaticThreshold) {
  const Fixture f;
  const EditSession s = f.session();
  EXPECT_LT((s.deformed_vertices() - f.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(s.thresholds().global, s.automatic_threshold());
  // Every cage vertex belongs to the root at the automatic threshold.
  EXPECT_EQ(s.control_points_of(0).size(), 8u);
  EXPECT_TRUE(s.selection().empty());
  EXPECT_FALSE(s.can_undo());
}

TEST(EditSession, SelectDiscardAndControlPointsFollowTheDefinition) {
  const Fixture f;
  EditSession s = f.session();
  const int upper = s.resolve_part("Upper", "", 0);
  s.apply(parse_command("threshold 0.2"));
  // Independent expectation: cage vertices with some W(i, j) > 0.2 over the part's vertices.
  std::vector<int> expected;
  for (int j = 0; j < 8; ++j) {
    bool in = false;
    for (const int i : f.parts.parts[static_cast<std::size_t>(upper)].vertices) in = in || f.W(i, j) > 0.2;
    if (in) expected.push_back(j);
  }
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(s.control_points_of(upper), expected);
  s.apply(parse_command("select part upper"));
  EXPECT_EQ(s.selection(), expected);
  s.apply(parse_command("select point 0"));
  s.apply(parse_command("discard point 0"));
  std::vector<int> without0 = expected;
  std::erase(without0, 0);
  EXPECT_EQ(s.selection(), without0);
  s.apply(parse_command("select all"));
  EXPECT_EQ(s.selection().size(), 8u);
  s.apply(parse_command("discard all"));
  EXPECT_TRUE(s.selection().empty());
  // Per-part threshold overrides the global one.
  s.apply(parse_command("threshold 0.99 part Upper"));
  EXPECT_TRUE(s.control_points_of(upper).empty());
  s.apply(parse_command("threshold auto part Upper"));
  EXPECT_EQ(s.control_points_of(upper), expected);
}

TEST(EditSession, TranslateMovesTheMeshAsWTimesC) {
  const Fixture f;
  EditSession s = f.session();
  s.apply(parse_command("select point 7"));
  s.apply(parse_command("translate 0.1 0.2 -0.3"));
  MatrixX3d C = f.cage.V;
  C.row(7) += Eigen::RowVector3d(0.1, 0.2, -0.3);
  EXPECT_LT((s.deformed_vertices() - f.W * C).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s.cage_positions() - C).cwiseAbs().maxCoeff(), 1e-15);
}

// The state's id names a history entry: undo and redo come back to the same ids, an edit made
// after an undo (the same position) gets a new one, and a restored history is all new states.
TEST(EditSession, EachStateHasItsOwnIdThroughUndoAndRedo) {
  const Fixture f;
  EditSession s = f.session();
  const std::uint64_t rest = s.state_id();
  s.apply(parse_command("select point 7"));
  EXPECT_EQ(s.state_id(), rest) << "a selection is no edit";
  s.apply(parse_command("translate 0.1 0 0"));
  const std::uint64_t a = s.state_id();
  EXPECT_NE(a, rest);
  s.apply(parse_command("undo"));
  EXPECT_EQ(s.state_id(), rest);
  s.apply(parse_command("redo"));
  EXPECT_EQ(s.state_id(), a);
  s.apply(parse_command("undo"));
  s.apply(parse_command("translate 0.1 0 0"));  // the same edit again, at the same position
  EXPECT_EQ(s.history_position(), 1u);
  EXPECT_NE(s.state_id(), a);
  EXPECT_NE(s.state_id(), rest);
  const std::uint64_t b = s.state_id();
  s.restore_history(s.history(), 1);
  EXPECT_NE(s.state_id(), b);
  EXPECT_NE(s.history()[0].id, rest);
}

// Values at the edge of double's range: axes are directions whatever their length, and an edit
// that would leave the range of numbers is refused, leaving the session as it was (before, NaN
// reached every vertex and the command reported success).
TEST(EditSession, HugeValuesGiveDirectionsOrAreRefusedNeverNaN) {
  const Fixture f;
  EditSession a = f.session(), b = f.session();
  for (EditSession* s : {&a, &b}) s->apply(parse_command("select all"));
  a.apply(parse_command("rotate 1e200 0 0  0 1e200 0"));
  b.apply(parse_command("rotate 1 0 0  0 1 0"));
  EXPECT_TRUE(a.deformed_vertices().allFinite());
  EXPECT_LT((a.deformed_vertices() - b.deformed_vertices()).cwiseAbs().maxCoeff(), 1e-12);
  a.apply(parse_command("stretch 3 1e200 0 0 selection"));
  b.apply(parse_command("stretch 3 1 0 0 selection"));
  EXPECT_LT((a.deformed_vertices() - b.deformed_vertices()).cwiseAbs().maxCoeff(), 1e-12);

  EditSession c = f.session();
  c.apply(parse_command("scale 1e300"));
  const MatrixX3d before = c.deformed_vertices();
  const std::size_t position = c.history_position();
  EXPECT_THROW(c.apply(parse_command("scale 1e300")), InputError);
  EXPECT_EQ(c.history_position(), position);
  EXPECT_EQ(c.deformed_vertices(), before);
  EXPECT_TRUE(c.cage_positions().allFinite());
}

TEST(EditSession, RotatingEverythingRotatesTheMeshAboutTheCageCentroid) {
  const Fixture f;
  EditSession s = f.session();
  s.apply(parse_command("select all"));
  s.apply(parse_command("rotate 1 0 0  0 1 0"));  // a quarter turn about +z
  const Eigen::Matrix3d R = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::RowVector3d c = f.cage.V.colwise().mean();  // the selected control points' centroid
  const MatrixX3d expected = ((f.mesh.V.rowwise() - c) * R.transpose()).rowwise() + c;
  EXPECT_LT((s.deformed_vertices() - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(EditSession, RotationBetweenAxes) {
  const Eigen::Vector3d a(1, 2, 3), b(-2, 0.5, 1);
  EXPECT_LT((rotation_between(a, b) * a.normalized() - b.normalized()).norm(), 1e-12);
  EXPECT_LT((rotation_between(a, a) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Eigen::Matrix3d half = rotation_between(a, -a);
  EXPECT_LT((half * a + a).norm(), 1e-12);
  EXPECT_NEAR(half.determinant(), 1.0, 1e-12);
}

TEST(EditSession, ScalingTheModelScalesAboutItsCentroid) {
  const Fixture f;
  EditSession s = f.session();
  const Eigen::Vector3d c = surface_centroid(f.mesh);
  s.apply(parse_command("scale 1.5"));
  const MatrixX3d expected = ((f.mesh.V.rowwise() - c.transpose()) * 1.5).rowwise() + c.transpose();
  EXPECT_LT((s.deformed_vertices() - expected).cwiseAbs().maxCoeff(), 1e-9);
  s.apply(parse_command("undo"));
  s.apply(parse_command("stretch 2 0 1 0"));
  MatrixX3d stretched = f.mesh.V;
  stretched.col(1) = (stretched.col(1).array() - c(1)) * 2.0 + c(1);
  EXPECT_LT((s.deformed_vertices() - stretched).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(EditSession, ScalingTheSelectionScalesAboutItsCentroid) {
  const Fixture f;
  EditSession s = f.session();
  s.apply(parse_command("select point 0"));
  s.apply(parse_command("select point 7"));
  s.apply(parse_command("scale 0.5 selection"));
  // Points 0 (-1,-1,-1) and 7 (1,1,1): centroid 0, halved.
  EXPECT_LT((s.cage_positions().row(0) - Eigen::RowVector3d(-0.5, -0.5, -0.5)).norm(), 1e-15);
  EXPECT_LT((s.cage_positions().row(7) - Eigen::RowVector3d(0.5, 0.5, 0.5)).norm(), 1e-15);
  EXPECT_EQ(s.cage_positions().row(1), f.cage.V.row(1));
}

TEST(EditSession, UndoRedoReset) {
  const Fixture f;
  EditSession s = f.session();
  s.apply(parse_command("select point 3"));
  s.apply(parse_command("translate 1 0 0"));
  const MatrixX3d after1 = s.cage_positions();
  s.apply(parse_command("translate 0 1 0"));
  const MatrixX3d after2 = s.cage_positions();
  s.apply(parse_command("undo"));
  EXPECT_EQ(s.cage_positions(), after1);
  s.apply(parse_command("undo"));
  EXPECT_EQ(s.cage_positions(), f.cage.V);
  EXPECT_LT((s.deformed_vertices() - f.W * f.cage.V).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NE(error_of(s, "undo").find("edit.script:4: nothing to undo"), std::string::npos);
  s.apply(parse_command("redo"));
  s.apply(parse_command("redo"));
  EXPECT_EQ(s.cage_positions(), after2);
  EXPECT_NE(error_of(s, "redo").find("nothing to redo"), std::string::npos);
  s.apply(parse_command("undo"));
  s.apply(parse_command("translate 0 0 5"));  // a new edit drops the redo branch
  EXPECT_FALSE(s.can_redo());
  s.apply(parse_command("reset"));
  EXPECT_EQ(s.cage_positions(), f.cage.V);
  s.apply(parse_command("undo"));  // reset is an edit too
  EXPECT_NE(s.cage_positions(), f.cage.V);
  EXPECT_EQ(s.history().back().label, "reset");
}

TEST(EditSession, ErrorsNameTheLineAndTheAlternatives) {
  const Fixture f;
  EditSession s = f.session();
  const std::string unknown = error_of(s, "select part Elbow");
  EXPECT_NE(unknown.find("edit.script:4: no part 'Elbow'; parts are:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("Upper"), std::string::npos);
  const std::string ambiguous = error_of(s, "select part Cap");
  EXPECT_NE(ambiguous.find("ambiguous: 2 parts match"), std::string::npos) << ambiguous;
  EXPECT_NE(ambiguous.find("Cap[k]"), std::string::npos);
  EXPECT_NE(error_of(s, "translate 1 0 0").find("nothing is selected"), std::string::npos);
  EXPECT_EQ(error_of(s, "select part Cap[2]"), "(no error)");
  EXPECT_NE(error_of(s, "select point 8").find("out of range (the cage has 8 control points"), std::string::npos);
  EXPECT_NE(error_of(s, "level 9").find("level 9 does not exist"), std::string::npos);
  EXPECT_NE(error_of(s, "select").find("nothing is hovered"), std::string::npos);
}

TEST(EditSession, HoverSelectAndViewCommands) {
  const Fixture f;
  EditSession s = f.session();
  s.set_hover({Hover::Kind::Point, 5});
  s.apply(parse_command("select"));
  EXPECT_EQ(s.selection(), std::vector<int>{5});
  s.apply(parse_command("discard"));
  EXPECT_TRUE(s.selection().empty());
  s.apply(parse_command("hide cage"));
  EXPECT_FALSE(s.view().cage_visible);
  s.apply(parse_command("show cage"));
  s.apply(parse_command("hide control points"));
  EXPECT_TRUE(s.view().cage_visible);
  EXPECT_FALSE(s.view().control_points_visible);
  EXPECT_THROW(s.apply(parse_command("save x.obj")), std::logic_error);
}

}  // namespace semcage
