// Gestures driving edits: the model's placement in the tracking space, commands carried into
// model coordinates, the preview protocol (a whole gesture is one edit), and the scripted demo
// session replayed end to end on the bundled sample.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <numbers>

#include "semcage/core/error.h"
#include "gesture_scenarios.h"
#include "semcage/gestures/demo_sequences.h"
#include "semcage/gestures/gesture_edits.h"
#include "semcage/gestures/hand_replay.h"
#include "semcage/gestures/hand_stream.h"
#include "semcage/io/project.h"
#include "test_support.h"
#include "semcage/view/camera.h"

namespace semcage::gestures {
namespace {

using Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

double angle(const Vector3d& a, const Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

struct Sample {
  io::Project project;
  std::unique_ptr<EditSession> session;
  Sample() {
    const std::string dir = SEMCAGE_SAMPLE_DIR;
    project = io::load_project({dir + "/critter.off", dir + "/critter_cage.off", dir + "/critter.triant", ""});
    session = std::make_unique<EditSession>(project.mesh, project.cage, project.weights.W, project.parts);
  }
};

GestureEvent event(GesturePhase phase, const std::string& command = "") {
  GestureEvent e;
  e.gesture = GestureKind::FingerDrag;
  e.phase = phase;
  if (!command.empty()) {
    e.has_command = true;
    e.command = parse_command(command);
  }
  if (phase == GesturePhase::End) e.reason = EndReason::Released;
  return e;
}

}  // namespace

TEST(PlaceInFront, CentresTheModelAheadAndBelowTheEyesAtTheGivenSize) {
  const Vector3d lo(-1, -2, -3), hi(3, 2, 1);
  const ModelPlacement p = place_in_front(View{}, lo, hi);  // no view: the default one
  EXPECT_NEAR(p.scale * (hi - lo).norm(), 0.4, 1e-12);
  EXPECT_LT((p.to_world(0.5 * (lo + hi)) - Vector3d(0, 1.6 - 0.3, -0.45)).norm(), 1e-12);
  EXPECT_LT((p.rotation.toRotationMatrix() - Eigen::Matrix3d::Identity()).norm(), 1e-12);

  // A viewer turned to look along -x: the model is ahead of them and its front (+z) faces them.
  View v;
  v.valid = true;
  v.position = Vector3d(1, 1.7, 2);
  v.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Vector3d::UnitY()));
  const ModelPlacement q = place_in_front(v, lo, hi, 0.5, 0.2, 1.0);
  const Vector3d centre = q.to_world(0.5 * (lo + hi));
  EXPECT_LT((centre - Vector3d(0.5, 1.5, 2)).norm(), 1e-12);
  const Vector3d front = q.to_world(0.5 * (lo + hi) + Vector3d::UnitZ()) - centre;
  EXPECT_GT(front.normalized().dot((v.position - centre).normalized()), 0.9);
  EXPECT_NEAR(front.norm(), q.scale, 1e-12);
}

TEST(ToModelFrame, CarriesTranslationsAndAxesIntoModelCoordinates) {
  ModelPlacement p;
  p.scale = 0.25;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()));
  p.translation = Vector3d(1, 2, 3);
  const Vector3d x(0.3, -0.2, 0.9);

  const Command t = to_model_frame(parse_command("translate 0.1 -0.05 0.02"), p);
  EXPECT_LT((p.to_world(x + t.a) - p.to_world(x) - Vector3d(0.1, -0.05, 0.02)).norm(), 1e-12);

  const Command r = to_model_frame(parse_command("rotate 1 0 0  0 1 0"), p);
  EXPECT_LT((p.rotation * r.a - Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((p.rotation * r.b - Vector3d::UnitY()).norm(), 1e-12);

  const Command s = to_model_frame(parse_command("stretch 1.5 0 0 1 selection"), p);
  EXPECT_LT((p.rotation * s.a - Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_EQ(s.value, 1.5);
  EXPECT_EQ(s.target, Target::Selection);
  EXPECT_EQ(to_model_frame(parse_command("scale 1.2"), p), parse_command("scale 1.2"));
}

TEST(GestureEditDriver, AWholeGestureIsOneEditOfItsLastValue) {
  Sample sample;
  EditSession& s = *sample.session;
  s.apply(parse_command("select all"));
  const std::size_t before = s.history_position();
  ModelPlacement p;
  p.scale = 0.5;
  GestureEditDriver d;
  EXPECT_TRUE(d.handle(event(GesturePhase::Begin), s, p).acknowledge);
  for (const char* c : {"translate 0.01 0 0", "translate 0.02 0 0", "translate 0.03 0.01 0"})
    EXPECT_TRUE(d.handle(event(GesturePhase::Update, c), s, p).changed);
  const auto end = d.handle(event(GesturePhase::End, "translate 0.03 0.01 0"), s, p);
  EXPECT_FALSE(end.error);
  EXPECT_EQ(s.history_position(), before + 1);
  const MatrixX3d expected = sample.project.cage.V.rowwise() + Eigen::RowVector3d(0.06, 0.02, 0);
  EXPECT_LT((s.cage_positions() - expected).cwiseAbs().maxCoeff(), 1e-12);
  // Undo takes the whole gesture back.
  s.apply(parse_command("undo"));
  EXPECT_LT((s.cage_positions() - sample.project.cage.V).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(GestureEditDriver, AnUndoDuringAGestureIsNotUndoneTwice) {
  Sample sample;
  EditSession& s = *sample.session;
  s.apply(parse_command("select all"));
  s.apply(parse_command("translate 0 0.05 0"));  // an edit before the gesture
  const std::size_t before = s.history_position();
  GestureEditDriver d;
  const ModelPlacement p;
  d.handle(event(GesturePhase::Begin), s, p);
  d.handle(event(GesturePhase::Update, "translate 0.01 0 0"), s, p);
  s.apply(parse_command("undo"));  // the user takes the preview back by hand
  d.handle(event(GesturePhase::Update, "translate 0.02 0 0"), s, p);
  d.handle(event(GesturePhase::End, "translate 0.02 0 0"), s, p);
  // The edit before the gesture stands, and the gesture's last value once: it neither undid
  // what came before it nor kept its undone preview.
  EXPECT_EQ(s.history_position(), before + 1);
  const MatrixX3d expected = sample.project.cage.V.rowwise() + Eigen::RowVector3d(0.02, 0.05, 0);
  EXPECT_LT((s.cage_positions() - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(GestureEditDriver, AFailingGestureSaysSoOnceAndChangesNothing) {
  Sample sample;
  EditSession& s = *sample.session;  // nothing selected: a drag cannot move anything
  GestureEditDriver d;
  const ModelPlacement p;
  d.handle(event(GesturePhase::Begin), s, p);
  const auto first = d.handle(event(GesturePhase::Update, "translate 0.01 0 0"), s, p);
  EXPECT_TRUE(first.error);
  EXPECT_NE(first.message.find("finger-drag"), std::string::npos) << first.message;
  const auto second = d.handle(event(GesturePhase::Update, "translate 0.02 0 0"), s, p);
  EXPECT_TRUE(second.message.empty());
  d.handle(event(GesturePhase::End, "translate 0.02 0 0"), s, p);
  EXPECT_EQ(s.history_position(), 0u);
  EXPECT_EQ(s.cage_positions(), sample.project.cage.V);
}

TEST(HandReplay, TheDemoSessionSelectsTheGazedPartThenDragsAndRotatesIt) {
  Sample sample;
  EditSession& s = *sample.session;
  const DemoSession demo = demo_session();
  HandReplay replay(demo.frames, "demo");
  const double radius = 0.02 * bounding_box_diagonal(sample.project.mesh.V);
  replay.attach(s, radius);
  const ModelPlacement& p = replay.driver().placement();

  // The part the gaze falls on, found here from the first frame's head pose.
  const View& view = demo.frames.front().view;
  const view::Ray gaze{p.to_model(view.position), p.direction_to_model(view.forward()).normalized()};
  const auto hit = view::ray_mesh(gaze, sample.project.mesh.V, sample.project.mesh.F);
  ASSERT_TRUE(hit.has_value()) << "the demo's gaze misses the sample";
  int gazed = -1;
  for (const int q : s.parts().parts_at_level(s.level())) {
    const auto& tris = s.parts().parts[static_cast<std::size_t>(q)].triangles;
    if (std::binary_search(tris.begin(), tris.end(), hit->first)) gazed = q;
  }
  ASSERT_GE(gazed, 0);

  replay.seek(replay.duration());
  EXPECT_TRUE(replay.finished());
  // Selecting is not an edit of the shape, so the history holds the drag and the rotation.
  ASSERT_EQ(s.history_position(), 2u) << "expected translate, rotate";
  EXPECT_EQ(s.selection(), s.control_points_of(gazed));
  const Command drag = parse_command(s.history()[1].label);
  ASSERT_EQ(drag.kind, CommandKind::Translate);
  // Within 5 mm of the index tip's displacement, in model units.
  EXPECT_LT((drag.a - p.displacement_to_model(demo.drag)).norm() * p.scale, 0.005) << s.history()[1].label;
  const Command turn = parse_command(s.history()[2].label);
  ASSERT_EQ(turn.kind, CommandKind::Rotate);
  EXPECT_NEAR(angle(turn.a, turn.b), demo.rotation_angle, 3 * kDeg) << s.history()[2].label;
  const Vector3d axis = p.rotation * turn.a.cross(turn.b).normalized();
  EXPECT_GT(std::abs(axis.y()), std::cos(5 * kDeg)) << "the hands turned about +Y";
}

// Both fists carry the scene: what was between the hands when they closed stays between them,
// the model's size follows their distance, and nothing is edited.
TEST(HandDriver, ASceneGrabCarriesTheModelWithTheHandsAndEditsNothing) {
  Sample sample;
  EditSession& s = *sample.session;
  for (std::uint64_t seed : {3u, 11u, 29u}) {
    const test::Trial trial = test::make_trial(GestureKind::SceneGrab, seed);
    HandDriver driver;
    driver.place(s, trial.frames.front().view);
    const ModelPlacement before = driver.placement();
    std::optional<Vector3d> held;  // the model point at the hands' midpoint at engage
    int engaged = 0;
    for (const TrackingFrame& f : trial.frames) {
      const HandDriver::Step step = driver.step(f, s);
      if (step.acknowledge) {
        ++engaged;
        const auto &l = driver.recognizer().hand(Side::Left), &r = driver.recognizer().hand(Side::Right);
        held = before.to_model(0.5 * (l.palm_position + r.palm_position));
      }
    }
    ASSERT_EQ(engaged, 1) << trial.name;
    EXPECT_EQ(s.history_position(), 0u) << "a scene grab is not an edit";
    const ModelPlacement& after = driver.placement();
    EXPECT_NEAR(after.scale / before.scale, trial.expect.stretch, 0.005 / trial.expect.stretch_d0) << trial.name;
    // The held point moved with the hands' midpoint (the true one, from the clean hands).
    const Vector3d moved_by = after.to_world(*held) - before.to_world(*held);
    EXPECT_LT((moved_by - trial.expect.translation).norm(), 0.006) << trial.name;
    // The model turned about +Y by the hands' turn.
    const Eigen::AngleAxisd turn(after.rotation * before.rotation.conjugate());
    EXPECT_NEAR(turn.angle() * (turn.axis().y() < 0 ? -1.0 : 1.0), trial.expect.yaw, 3 * kDeg) << trial.name;
    EXPECT_LT(std::abs(std::abs(turn.axis().y()) - 1.0), 1e-6);
  }
}

TEST(HandReplay, DrawsEveryValidJointAndBoneInModelCoordinates) {
  Sample sample;
  const DemoSession demo = demo_session();
  HandReplay replay(demo.frames, "demo");
  replay.attach(*sample.session, 0.01);
  replay.seek(1.0);  // the right hand only, clean
  const TrackingFrame* f = replay.current();
  ASSERT_NE(f, nullptr);
  ASSERT_FALSE(f->left.active);
  ASSERT_TRUE(f->right.active);
  const std::vector<view::Capsule> c = replay.capsules();
  ASSERT_EQ(c.size(), static_cast<std::size_t>(kJointCount - 1 + kHandBoneCount));
  const ModelPlacement& p = replay.driver().placement();
  const Vector3d tip = p.to_model(f->right[HandJoint::IndexTip].position);
  bool found = false;
  for (const auto& k : c) found = found || (k.a.cast<double>() - tip).norm() < 1e-5 * (1 + tip.norm());
  EXPECT_TRUE(found);
  for (const auto& k : c) EXPECT_GT(k.radius, 0.0f);
}

TEST(HandReplay, ABadStreamNamesItsFileAndLine) {
  const std::string path = ::testing::TempDir() + "/bad.hands";
  {
    std::ofstream out(path);
    out << "semcage-hands 1\nt 0.1 head - left - right 3 1 2 3\n";
  }
  try {
    HandReplay::load(path);
    FAIL() << "a hand with 3 joints was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 2u);
  }
}

}  // namespace semcage::gestures
