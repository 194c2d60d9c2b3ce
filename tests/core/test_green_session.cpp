// Editing with Green coordinates: the session deforms by phi C + psi (s N(C)) in every path
// (commands, previews, undo), checked against green_deform of the same cage.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "semcage/core/edit_session.h"
#include "semcage/core/green_coordinates.h"
#include "semcage/io/project.h"
#include "test_support.h"

namespace semcage {
namespace {

struct GreenSample {
  io::Project project;
  GreenCoordinates g;
  std::unique_ptr<EditSession> session;
  GreenSample() {
    const std::string d = SEMCAGE_SAMPLE_DIR;
    io::LoadOptions o;
    o.coordinates = io::CoordinateType::Green;
    project = io::load_project({d + "/critter.off", d + "/critter_cage.off", d + "/critter.triant", ""}, o);
    g = green_coordinates(project.mesh.V, project.cage);  // independently of the loader
    session = io::make_session(project);
  }
  double diagonal() const { return bounding_box_diagonal(project.mesh.V); }
  MatrixX3d expected() const { return green_deform(g, project.cage, session->cage_positions()); }
};

double max_distance(const MatrixX3d& a, const MatrixX3d& b) { return (a - b).rowwise().norm().maxCoeff(); }

}  // namespace

TEST(GreenSession, TheLoaderComputesGreenCoordinatesAndTheRestMeshIsReproduced) {
  GreenSample s;
  EXPECT_EQ(s.project.weights.coordinate_name, "Green Coordinates");
  EXPECT_TRUE(s.session->has_face_weights());
  EXPECT_EQ(s.project.weights.face_weights.cols(), s.project.cage.num_faces());
  EXPECT_LT(max_distance(s.session->deformed_vertices(), s.project.mesh.V), 1e-9 * s.diagonal());
}

// The session edits with its project's face weights themselves (Green coordinates' biggest
// matrix: #V x #F), and --storage float holds them as floats too.
TEST(GreenSession, TheFaceWeightsAreSharedAndFloatStorageHalvesThem) {
  GreenSample s;
  ASSERT_EQ(s.project.weights.face_weights.storage(), WeightStorage::Double);
  EXPECT_EQ(&s.session->face_weights().as_double(), &s.project.weights.face_weights.as_double()) << "copied";
  const std::string d = SEMCAGE_SAMPLE_DIR;
  io::LoadOptions o;
  o.coordinates = io::CoordinateType::Green;
  o.storage = WeightStorage::Float;
  const io::Project f = io::load_project({d + "/critter.off", d + "/critter_cage.off", d + "/critter.triant", ""}, o);
  ASSERT_EQ(f.weights.face_weights.storage(), WeightStorage::Float);
  EXPECT_EQ(f.weights.face_weights.bytes() * 2, s.project.weights.face_weights.bytes());
  const auto fs = io::make_session(f);
  for (EditSession* e : {s.session.get(), fs.get()}) {
    e->apply(parse_command("level 1"));
    e->apply(parse_command("select part Head"));
    e->apply(parse_command("translate 0.3 0.1 0"));
  }
  EXPECT_LT(max_distance(fs->deformed_vertices(), s.expected()), 1e-6 * s.diagonal()) << "float rounding only";
  EXPECT_GT(max_distance(fs->deformed_vertices(), s.project.mesh.V), 0.1);
}

TEST(GreenSession, EditsPreviewsAndUndoFollowTheGreenDeformation) {
  GreenSample s;
  EditSession& e = *s.session;
  e.apply(parse_command("level 1"));
  e.apply(parse_command("select part Head"));
  ASSERT_FALSE(e.selection().empty());
  e.apply(parse_command("translate 0.3 0.1 0"));
  EXPECT_LT(max_distance(e.deformed_vertices(), s.expected()), 1e-12 * s.diagonal());
  EXPECT_GT(max_distance(e.deformed_vertices(), s.project.mesh.V), 0.1);  // the head moved
  // Not what the same vertex weights alone would give: the face terms act.
  EXPECT_GT(max_distance(e.deformed_vertices(), s.g.phi * e.cage_positions()), 1e-6);
  const MatrixX3d after_translate = e.deformed_vertices();
  e.preview(parse_command("rotate 1 0 0 0 1 0"));
  // The preview's per-frame path keeps its fixed parts as floats (core/selection_deformer.h).
  EXPECT_LT(max_distance(e.deformed_vertices(), s.expected()), 1e-6 * s.diagonal());
  e.commit_preview();
  EXPECT_LT(max_distance(e.deformed_vertices(), s.expected()), 1e-12 * s.diagonal());
  e.apply(parse_command("undo"));
  EXPECT_LT(max_distance(e.deformed_vertices(), after_translate), 1e-12 * s.diagonal());
}

// The per-frame path (the selection's affine map for phi, the moving faces' terms for psi)
// against the full Green deformation of the same cage, through selections that change, commits
// and cancels.
TEST(GreenSession, RandomPreviewsNeverDriftFromTheFullGreenDeformation) {
  GreenSample s;
  EditSession& e = *s.session;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int points = static_cast<int>(s.project.cage.num_vertices());
  std::uniform_int_distribution<int> point(0, points - 1), op(0, 9);
  e.apply(parse_command("select point 0"));
  auto rnd = [&] { return std::to_string(0.1 * u(rng)); };
  double worst = 0.0;
  int previews = 0;
  for (int step = 0; step < 400; ++step) {
    const int o = op(rng);
    if (o == 0) {
      e.apply(parse_command((u(rng) > 0 ? "select point " : "discard point ") + std::to_string(point(rng))));
      if (e.selection().empty()) e.apply(parse_command("select point " + std::to_string(point(rng))));
    } else if (o == 1) {
      e.commit_preview();
    } else if (o == 2) {
      e.cancel_preview();
    } else if (o == 3) {
      e.preview(parse_command("rotate 1 0 0  " + rnd() + " 1 " + rnd()));
      ++previews;
    } else if (o == 4) {
      e.preview(parse_command("stretch " + std::to_string(1.0 + 0.2 * u(rng)) + " 1 0 0 selection"));
      ++previews;
    } else {
      e.preview(parse_command("translate " + rnd() + " " + rnd() + " " + rnd()));
      ++previews;
    }
    worst = std::max(worst, max_distance(e.deformed_vertices(), s.expected()));
  }
  EXPECT_GT(previews, 200);
  EXPECT_LT(worst, 1e-5 * s.diagonal()) << "float rounding of the per-frame path";
  // And the face terms are not left out: the same previews with phi alone would be far off.
  EXPECT_GT(max_distance(e.deformed_vertices(), s.g.phi * e.cage_positions()), 1e-4 * s.diagonal());
}

TEST(GreenSession, MovingTheWholeCageRigidlyMovesTheMeshRigidly) {
  GreenSample s;
  EditSession& e = *s.session;
  e.apply(parse_command("select all"));
  e.apply(parse_command("translate 1 2 3"));
  const MatrixX3d moved = s.project.mesh.V.rowwise() + Eigen::RowVector3d(1, 2, 3);
  EXPECT_LT(max_distance(e.deformed_vertices(), moved), 1e-9 * s.diagonal());
}

TEST(GreenSession, FaceWeightsOfTheWrongSizeAreRefused) {
  GreenSample s;
  EXPECT_THROW(s.session->set_face_weights(Eigen::MatrixXd(Eigen::MatrixXd::Zero(3, 3))), std::invalid_argument);
}

}  // namespace semcage
