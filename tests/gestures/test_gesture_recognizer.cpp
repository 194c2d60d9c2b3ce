// The recogniser's behaviour, gesture by gesture, on clean synthetic hands (gesture_scenarios.h
// scores it on noisy ones): what each gesture emits, how it ends, what tracking loss, bad joints,
// stop() and reset() do, and that a front end following the protocol ends with one undoable
// command per gesture.

#include "semcage/gestures/gesture_recognizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "semcage/core/edit_session.h"
#include "semcage/core/parts.h"
#include "gesture_scenarios.h"
#include "semcage/gestures/synthetic_hand.h"
#include "test_support.h"

namespace semcage::gestures {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

HandPose at(HandPose shape, const Vector3d& p, const Quaterniond& q = Quaterniond::Identity()) {
  shape.palm_position = p;
  shape.palm_orientation = q;
  return shape;
}

HandPose untracked() {
  HandPose p;
  p.tracked = false;
  return p;
}

std::vector<TrackingFrame> frames(const PoseTrack& left, const PoseTrack& right, const View& view = default_view()) {
  return render_sequence(
      [&](double t, HandPose& l, HandPose& r, View& v) {
        l = left.at(t);
        r = right.at(t);
        v = view;
      },
      std::max(left.duration(), right.duration()));
}

std::vector<GestureEvent> run(const std::vector<TrackingFrame>& fs, const GestureOptions& o = {}) {
  GestureRecognizer r(o);
  return test::run(r, fs);
}

std::vector<GestureEvent> of_phase(const std::vector<GestureEvent>& es, GesturePhase p) {
  std::vector<GestureEvent> out;
  for (const GestureEvent& e : es)
    if (e.phase == p) out.push_back(e);
  return out;
}

int engagements(const std::vector<GestureEvent>& es) {
  int n = 0;
  for (const GestureEvent& e : es) n += e.acknowledge();
  return n;
}

const Vector3d kFront(0.05, 1.35, -0.4);  // in the middle of the default view's lower half

// The right hand relaxed, then pointing, still, then moved by d, still, then opened.
PoseTrack drag_track(const Vector3d& d, double move = 0.6) {
  const Quaterniond q = palm_orientation(Vector3d(-0.3, -1, 0), Vector3d(0, 0, -1));
  HandPose opened = open_hand();
  opened.curl[1] = pointing_hand().curl[1];
  PoseTrack h(at(relaxed_hand(), kFront, q));
  h.hold(0.4)
      .move_to(at(pointing_hand(), kFront, q), 0.25)
      .hold(0.5)
      .move_to(at(pointing_hand(), kFront + d, q), move)
      .hold(0.4)
      .move_to(at(opened, kFront + d, q), 0.3)
      .hold(0.5);
  return h;
}

// ---- Finger-drag ---------------------------------------------------------------------------------

TEST(GestureRecognizer, DragFollowsTheIndexTipAsOneCommandFromItsStart) {
  const Vector3d d(0.12, -0.04, 0.05);
  const auto es = run(frames(PoseTrack(untracked()), drag_track(d)));
  EXPECT_EQ(test::protocol_error(es), "");
  ASSERT_EQ(of_phase(es, GesturePhase::Begin).size(), 1u);
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(ends[0].gesture, GestureKind::FingerDrag);
  EXPECT_EQ(ends[0].hand, Side::Right);
  EXPECT_EQ(ends[0].reason, EndReason::Released);
  ASSERT_TRUE(ends[0].has_command);
  EXPECT_EQ(ends[0].command.kind, CommandKind::Translate);
  EXPECT_LT((ends[0].command.a - d).norm(), 0.001) << to_string(ends[0].command);
  // Updates grow towards d: each is the whole translation from the start, not a step.
  const auto updates = of_phase(es, GesturePhase::Update);
  ASSERT_GT(updates.size(), 10u);
  EXPECT_LT(updates.front().command.a.norm(), 0.01);
  EXPECT_EQ(engagements(es), 1);
}

// The front end's side of the protocol, against a real edit session: undo the previous preview,
// apply the new one; the drag ends as one command in the history, the one a script would hold.
TEST(GestureRecognizer, AFrontEndFollowingTheProtocolRecordsOneEdit) {
  Mesh mesh = semcage::test::box(-0.3, 0.3);
  Mesh cage = semcage::test::box();
  Weights W = mean_value_coordinates(mesh.V, cage);
  PartHierarchy parts = build_part_hierarchy({}, mesh, "box", "box.triant");
  EditSession session(mesh, cage, W, parts);
  session.apply(parse_command("select all"));
  const std::size_t start = session.history_position();

  const Vector3d d(0.1, 0.05, -0.02);
  bool previewing = false;
  Command final_command;
  for (const GestureEvent& e : run(frames(PoseTrack(untracked()), drag_track(d)))) {
    if (e.phase == GesturePhase::Update) {
      if (previewing) session.apply(parse_command("undo"));
      session.apply(e.command);
      previewing = true;
    } else if (e.phase == GesturePhase::End) {
      final_command = e.command;
      previewing = false;
    }
  }
  // One entry past the start, labelled with the final command; redo has nothing beyond it.
  ASSERT_EQ(session.history_position(), start + 1);
  EXPECT_EQ(session.history()[session.history_position()].label, to_string(final_command));
  const MatrixX3d moved = session.cage_positions() - cage.V;
  for (Eigen::Index i = 0; i < moved.rows(); ++i) EXPECT_LT((moved.row(i).transpose() - final_command.a).norm(), 1e-12);
  EXPECT_LT((final_command.a - d).norm(), 0.001);
}

TEST(GestureRecognizer, ALeftHandedDragUsesTheLeftIndex) {
  GestureOptions o;
  o.drag_hand = Side::Left;
  const Vector3d d(-0.08, 0.02, 0.03);
  PoseTrack right = drag_track(d);
  // Mirror the track onto the left hand: same poses, x negated.
  PoseTrack left(untracked());
  left = PoseTrack(at(relaxed_hand(), Vector3d(-kFront.x(), kFront.y(), kFront.z())));
  const Vector3d p0(-kFront.x(), kFront.y(), kFront.z());
  HandPose opened = open_hand();
  opened.curl[1] = pointing_hand().curl[1];
  left.hold(0.4)
      .move_to(at(pointing_hand(), p0), 0.25)
      .hold(0.5)
      .move_to(at(pointing_hand(), p0 + d), 0.6)
      .hold(0.4)
      .move_to(at(opened, p0 + d), 0.3)
      .hold(0.5);
  const auto es = run(frames(left, PoseTrack(untracked())), o);
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(ends[0].hand, Side::Left);
  EXPECT_LT((ends[0].command.a - d).norm(), 0.001);
  // ... and the right index does nothing then.
  EXPECT_EQ(engagements(run(frames(PoseTrack(untracked()), right), o)), 0);
}

// Tracking lost mid-drag: the drag holds through the grace period, then ends with the value it
// had when the hand was lost (no Update after the loss, so no jump); the hand coming back still
// pointing does not start another drag until it has left the pose.
TEST(GestureRecognizer, TrackingLostMidDragEndsItWithoutAJump) {
  const Vector3d d(0.1, 0.0, 0.0);
  PoseTrack r = drag_track(d, 1.0);
  std::vector<TrackingFrame> fs = frames(PoseTrack(untracked()), r);
  // Lose the hand for 0.5 s halfway through the move (t = 1.15 + 0.5), garbage in its joints.
  const double lost_from = 1.65, lost_to = 2.15;
  for (TrackingFrame& f : fs)
    if (f.t >= lost_from && f.t < lost_to) {
      f.right.active = false;
      for (JointLocation& j : f.right.joints) j.position = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
  const auto es = run(fs);
  EXPECT_EQ(test::protocol_error(es), "");
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_GE(ends.size(), 1u);
  EXPECT_EQ(ends[0].reason, EndReason::TrackingLost);
  const GestureOptions o;
  EXPECT_NEAR(ends[0].t, lost_from + o.tracking_grace, 0.02);
  Command last_before_loss;
  for (const GestureEvent& e : es) {
    if (e.phase == GesturePhase::Update && e.t >= lost_from && e.t <= ends[0].t)
      ADD_FAILURE() << "update while lost: " << describe(e);
    if (e.phase == GesturePhase::Update && e.t < lost_from) last_before_loss = e.command;
  }
  EXPECT_EQ(ends[0].command, last_before_loss);
  EXPECT_GT(ends[0].command.a.x(), 0.02);
  EXPECT_LT(ends[0].command.a.x(), 0.09);
  // The hand came back pointing: no second drag.
  EXPECT_EQ(of_phase(es, GesturePhase::Begin).size(), 1u);
}

TEST(GestureRecognizer, ShortDropoutsAndBadJointsDoNotDisturbADrag) {
  const Vector3d d(0.15, 0.05, -0.05);
  std::vector<TrackingFrame> fs = frames(PoseTrack(untracked()), drag_track(d, 0.8));
  Random rng(3);
  for (std::size_t i = 0; i < fs.size(); ++i) {
    HandFrame& h = fs[i].right;
    if (i % 40 == 20) {  // a 3-frame dropout every 0.44 s
      for (std::size_t k = i; k < i + 3 && k < fs.size(); ++k) fs[k].right.active = false;
    }
    for (JointLocation& j : h.joints) {
      const double u = rng.uniform();
      if (u < 0.03) {
        j.flags = 0;  // invalid, garbage position
        j.position = Vector3d(1e9, -1e9, std::numeric_limits<double>::quiet_NaN());
      } else if (u < 0.04) {
        j.position.x() = std::numeric_limits<double>::infinity();  // "valid" but not finite
      } else if (u < 0.05) {
        j.position += Vector3d(0.0, 0.5, 0.0);  // a tracker glitch, half a metre off
      } else if (u < 0.06) {
        j.position += Vector3d(0.06, 0.0, 0.0);  // a one-frame spike no finger can make
      }
    }
  }
  const auto es = run(fs);
  EXPECT_EQ(test::protocol_error(es), "");
  EXPECT_EQ(engagements(es), 1);
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(ends[0].reason, EndReason::Released);
  EXPECT_LT((ends[0].command.a - d).norm(), 0.003) << to_string(ends[0].command);
}

TEST(GestureRecognizer, AHandThatComesBackElsewhereEndsTheGesture) {
  std::vector<TrackingFrame> fs = frames(PoseTrack(untracked()), drag_track(Vector3d(0.05, 0, 0)));
  // Two frames lost at t = 1.0 (the drag is on), then the hand is 25 cm away (re-localised).
  for (TrackingFrame& f : fs) {
    if (f.t >= 1.0 && f.t < 1.023) f.right.active = false;
    if (f.t >= 1.023)
      for (JointLocation& j : f.right.joints) j.position.y() += 0.25;
  }
  const auto es = run(fs);
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_GE(ends.size(), 1u);
  EXPECT_EQ(ends[0].reason, EndReason::TrackingLost);
  EXPECT_LT(ends[0].t, 1.04);
  EXPECT_LT(ends[0].command.a.norm(), 0.01);  // the value before the jump
}

// ---- Rotation --------------------------------------------------------------------------------------

// Both hands open, palms facing across a centre c, turned by `angle` about +Y, then closed.
void add_rotation(PoseTrack& l, PoseTrack& r, double from, double angle, double hold = 0.5) {
  const Vector3d c(0.0, 1.35, -0.45);
  auto place = [&](double a, Side s, const HandPose& shape) {
    const Eigen::AngleAxisd R(a, Vector3d::UnitY());
    const Vector3d axis = R * Vector3d::UnitX();
    const double sign = s == Side::Left ? -1.0 : 1.0;
    return at(shape, c + sign * 0.14 * axis, palm_orientation(-sign * axis, R * Vector3d(0, 0.3, -1)));
  };
  l.move_to(place(from, Side::Left, relaxed_hand()), 0.4).move_to(place(from, Side::Left, open_hand()), 0.3).hold(hold);
  r.move_to(place(from, Side::Right, relaxed_hand()), 0.4)
      .move_to(place(from, Side::Right, open_hand()), 0.3)
      .hold(hold);
  // The turn, in small steps so the hands stay on their circle.
  for (int k = 1; k <= 10; ++k) {
    l.move_to(place(from + angle * k / 10, Side::Left, open_hand()), 0.08);
    r.move_to(place(from + angle * k / 10, Side::Right, open_hand()), 0.08);
  }
  l.hold(0.4).move_to(place(from + angle, Side::Left, fist()), 0.3).hold(0.5);
  r.hold(0.4).move_to(place(from + angle, Side::Right, fist()), 0.3).hold(0.5);
}

TEST(GestureRecognizer, RotationFollowsThePalmToPalmAxisAndRepeats) {
  PoseTrack l(untracked()), r(untracked());
  add_rotation(l, r, 0.0, 40 * kDeg);
  add_rotation(l, r, 40 * kDeg, 35 * kDeg);  // close, reopen, turn again: a larger rotation
  const auto es = run(frames(l, r));
  EXPECT_EQ(test::protocol_error(es), "");
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_EQ(ends.size(), 2u);
  const double expected[] = {40 * kDeg, 35 * kDeg};
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(ends[k].gesture, GestureKind::Rotation);
    EXPECT_TRUE(ends[k].two_handed);
    EXPECT_EQ(ends[k].reason, EndReason::Released);
    const Command& c = ends[k].command;
    ASSERT_EQ(c.kind, CommandKind::Rotate);
    const double angle = std::atan2(c.a.cross(c.b).norm(), c.a.dot(c.b));
    EXPECT_NEAR(angle, expected[k], 1 * kDeg);
    EXPECT_GT(c.a.cross(c.b).normalized().dot(Vector3d::UnitY()), 0.99);  // about +Y
  }
  EXPECT_EQ(engagements(es), 2);
}

// ---- Scaling ---------------------------------------------------------------------------------------

// One hand raised in the middle of the view for `hold` seconds, then out of the view to the right.
PoseTrack scaling_track(const HandPose& shape, double hold) {
  const Vector3d centre(0.0, 1.6, -0.45);
  const Quaterniond q = palm_orientation(Vector3d(0, 0, -1), Vector3d(0, 1, -0.5));
  PoseTrack h(at(relaxed_hand(), Vector3d(0.25, 1.0, -0.2)));
  h.hold(0.3)
      .move_to(at(shape, centre, q), 0.7)
      .hold(hold)
      .move_to(at(shape, centre + Vector3d(0.8, 0, 0.1), q), 0.4)
      .hold(0.3);
  return h;
}

TEST(GestureRecognizer, ScalingGrowsWithAnOpenHandAndShrinksWithAFistUntilTheHandLeavesTheView) {
  const GestureOptions o;
  for (const bool grow : {true, false}) {
    const auto es = run(frames(PoseTrack(untracked()), scaling_track(grow ? open_hand() : fist(), 2.0)));
    EXPECT_EQ(test::protocol_error(es), "");
    const auto begins = of_phase(es, GesturePhase::Begin);
    const auto ends = of_phase(es, GesturePhase::End);
    ASSERT_EQ(begins.size(), 1u);
    ASSERT_EQ(ends.size(), 1u);
    EXPECT_EQ(ends[0].gesture, GestureKind::Scaling);
    EXPECT_EQ(ends[0].reason, EndReason::Released);  // left the field of view
    ASSERT_EQ(ends[0].command.kind, CommandKind::Scale);
    EXPECT_EQ(ends[0].command.target, Target::Model);
    const double seconds = std::log(ends[0].command.value) / std::log(o.scale_rate);
    // Engaged 0.6 s into the 2 s hold; it scaled until the hand left the view.
    EXPECT_NEAR(std::abs(seconds), ends[0].t - begins[0].t, 0.02);
    EXPECT_GT(std::abs(seconds), 1.2);
    EXPECT_EQ(seconds > 0, grow);
  }
}

TEST(GestureRecognizer, NoScalingWithoutAViewOrForAHandThatIsNotRaised) {
  View none;  // invalid
  EXPECT_EQ(engagements(run(frames(PoseTrack(untracked()), scaling_track(open_hand(), 2.0), none))), 0);
  // The same open hand flat, palm down, in the middle of the view: no scaling (and no swipe).
  PoseTrack flat(at(relaxed_hand(), Vector3d(0.25, 1.0, -0.2)));
  flat.hold(0.3).move_to(at(open_hand(), Vector3d(0.0, 1.45, -0.45)), 0.7).hold(2.0);
  View down = default_view();
  down.orientation = Quaterniond(Eigen::AngleAxisd(-18 * kDeg, Vector3d::UnitX()));
  EXPECT_EQ(engagements(run(frames(PoseTrack(untracked()), flat, down))), 0);
}

// ---- Swipe -----------------------------------------------------------------------------------------

TEST(GestureRecognizer, SwipeDownIsNextLevelUpIsPreviousAndTheWayBackIsIgnored) {
  for (const bool down : {true, false}) {
    const Vector3d p0(0.05, down ? 1.45 : 1.25, -0.4);
    const Vector3d p1 = p0 + Vector3d(0, down ? -0.22 : 0.22, 0);
    PoseTrack h(at(relaxed_hand(), p0));
    // Swipe in 0.18 s (peak 2.3 m/s); back in 0.35 s (peak 1.2 m/s, past the swipe speed, but
    // opposite and within the return window).
    h.hold(0.4)
        .move_to(at(open_hand(), p0), 0.3)
        .hold(0.3)
        .move_to(at(open_hand(), p1), 0.18)
        .hold(0.2)
        .move_to(at(open_hand(), p0), 0.35)
        .hold(0.3)
        .move_to(at(relaxed_hand(), p0), 0.3)
        .hold(0.3);
    const auto es = run(frames(PoseTrack(untracked()), h));
    const auto triggers = of_phase(es, GesturePhase::Trigger);
    ASSERT_EQ(triggers.size(), 1u) << (down ? "down" : "up");
    EXPECT_EQ(triggers[0].gesture, GestureKind::Swipe);
    EXPECT_EQ(triggers[0].command.kind, down ? CommandKind::NextLevel : CommandKind::PreviousLevel);
    EXPECT_EQ(engagements(es), 1);
  }
}

TEST(GestureRecognizer, SlowlyLoweringAnOpenHandIsNoSwipe) {
  const Vector3d p0(0.05, 1.45, -0.4);
  PoseTrack h(at(open_hand(), p0));
  h.hold(0.5).move_to(at(open_hand(), p0 - Vector3d(0, 0.3, 0)), 0.8).hold(0.5);  // peak 0.7 m/s
  EXPECT_EQ(engagements(run(frames(PoseTrack(untracked()), h))), 0);
}

// ---- Pinch and stretch -----------------------------------------------------------------------------

TEST(GestureRecognizer, APinchSelectsOncePerPinch) {
  const Quaterniond q = palm_orientation(Vector3d(-1, -1, 0), Vector3d(0, 0.2, -1));
  PoseTrack h(at(relaxed_hand(), kFront, q));
  h.hold(0.4)
      .move_to(at(pinching_hand(), kFront, q), 0.25)
      .hold(1.5)  // held long: still one select
      .move_to(at(relaxed_hand(), kFront, q), 0.25)
      .hold(0.4)
      .move_to(at(pinching_hand(), kFront, q), 0.25)
      .hold(0.3)
      .move_to(at(relaxed_hand(), kFront, q), 0.25)
      .hold(0.4);
  const auto es = run(frames(PoseTrack(untracked()), h));
  const auto triggers = of_phase(es, GesturePhase::Trigger);
  ASSERT_EQ(triggers.size(), 2u);
  for (const GestureEvent& e : triggers) {
    EXPECT_EQ(e.gesture, GestureKind::Select);
    EXPECT_EQ(to_string(e.command), "select");
  }
}

TEST(GestureRecognizer, AHandArrivingAlreadyPinchedSelectsNothing) {
  const Quaterniond q = palm_orientation(Vector3d(-1, -1, 0), Vector3d(0, 0.2, -1));
  PoseTrack h(untracked());
  h.hold(0.3).move_to(at(pinching_hand(), kFront, q), 1.0 / 90).hold(1.0);  // holding a pen, say
  EXPECT_EQ(engagements(run(frames(PoseTrack(untracked()), h))), 0);
}

TEST(GestureRecognizer, TwoPinchesPulledApartStretchAlongTheAxisBetweenThemAndSelectNothing) {
  const Quaterniond ql = palm_orientation(Vector3d(0.5, -1, 0), Vector3d(0.2, 0.2, -1));
  const Quaterniond qr = palm_orientation(Vector3d(-0.5, -1, 0), Vector3d(-0.2, 0.2, -1));
  const Vector3d c(0.0, 1.35, -0.42);
  const Vector3d a = Vector3d(1, 0.2, 0).normalized();
  PoseTrack l(at(relaxed_hand(), c - 0.15 * a, ql)), r(at(relaxed_hand(), c + 0.15 * a, qr));
  l.hold(0.4)
      .move_to(at(pinching_hand(), c - 0.15 * a, ql), 0.2)
      .hold(0.5)
      .move_to(at(pinching_hand(), c - 0.25 * a, ql), 0.7)
      .hold(0.4)
      .move_to(at(relaxed_hand(), c - 0.25 * a, ql), 0.25)
      .hold(0.4);
  r.hold(0.4)
      .move_to(at(pinching_hand(), c + 0.15 * a, qr), 0.2)
      .hold(0.5)
      .move_to(at(pinching_hand(), c + 0.25 * a, qr), 0.7)
      .hold(0.4)
      .move_to(at(relaxed_hand(), c + 0.25 * a, qr), 0.25)
      .hold(0.4);
  const auto es = run(frames(l, r));
  EXPECT_EQ(test::protocol_error(es), "");
  EXPECT_EQ(engagements(es), 1);
  const auto ends = of_phase(es, GesturePhase::End);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(ends[0].gesture, GestureKind::Stretch);
  const Command& cmd = ends[0].command;
  ASSERT_EQ(cmd.kind, CommandKind::Stretch);
  EXPECT_EQ(cmd.target, Target::Selection);
  // The pinch points start about 0.3 - 2 x 0.06 m apart and part by 0.2 m.
  const HandFrame hl = synthesize_hand(l.at(1.0), Side::Left), hr = synthesize_hand(r.at(1.0), Side::Right);
  const Vector3d pl = 0.5 * (hl[HandJoint::ThumbTip].position + hl[HandJoint::IndexTip].position);
  const Vector3d pr = 0.5 * (hr[HandJoint::ThumbTip].position + hr[HandJoint::IndexTip].position);
  const double d0 = (pr - pl).norm();
  EXPECT_NEAR(cmd.value, ((pr - pl) + 0.2 * a).norm() / d0, 0.01);
  EXPECT_GT(cmd.a.normalized().dot((pr - pl).normalized()), std::cos(1 * kDeg));
}

// ---- stop, reset, time, options --------------------------------------------------------------------

TEST(GestureRecognizer, StopEndsTheGestureAndResetForgetsEverything) {
  const std::vector<TrackingFrame> fs = frames(PoseTrack(untracked()), drag_track(Vector3d(0.1, 0, 0)));
  GestureRecognizer r;
  std::size_t i = 0;
  for (; i < fs.size() && !r.active(); ++i) r.update(fs[i]);
  ASSERT_TRUE(r.active());
  for (; i < fs.size() && fs[i].t < 1.6; ++i) r.update(fs[i]);
  const auto stopped = r.stop();
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_EQ(stopped[0].phase, GesturePhase::End);
  EXPECT_EQ(stopped[0].reason, EndReason::Stopped);
  EXPECT_TRUE(stopped[0].has_command);
  EXPECT_FALSE(r.active());
  EXPECT_TRUE(r.stop().empty());  // nothing left to stop
  // The pose is still held: no new drag until it is formed again.
  for (; i < fs.size() && fs[i].t < 2.2; ++i)
    for (const GestureEvent& e : r.update(fs[i])) EXPECT_FALSE(e.acknowledge()) << describe(e);
  EXPECT_TRUE(r.reset().empty());
  EXPECT_FALSE(r.hand(Side::Right).present);
}

TEST(GestureRecognizer, FramesThatDoNotAdvanceInTimeAreIgnored) {
  const std::vector<TrackingFrame> fs = frames(PoseTrack(untracked()), drag_track(Vector3d(0.1, 0, 0)));
  GestureRecognizer r;
  std::vector<GestureEvent> es;
  for (const TrackingFrame& f : fs) {
    for (const GestureEvent& e : r.update(f)) es.push_back(e);
    TrackingFrame stale = f;
    stale.t -= 0.5;
    EXPECT_TRUE(r.update(stale).empty());
    stale.t = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(r.update(stale).empty());
    EXPECT_TRUE(r.update(f).empty());  // the same time again
  }
  EXPECT_EQ(of_phase(es, GesturePhase::End).size() + (r.active() ? 1 : 0), 1u);
}

TEST(GestureRecognizer, DisabledGesturesNeverEngage) {
  GestureOptions o;
  o.enable_drag = o.enable_rotation = o.enable_scaling = o.enable_swipe = o.enable_select = o.enable_stretch =
      o.enable_grab = false;
  for (int k = 0; k < kGestureKindCount; ++k)
    EXPECT_EQ(engagements(run(test::make_trial(static_cast<GestureKind>(k), 7, o).frames, o)), 0) << k;
}

TEST(GestureRecognizer, NamesOfGesturesAndReasons) {
  EXPECT_EQ(gesture_name(GestureKind::FingerDrag), "finger-drag");
  EXPECT_EQ(gesture_name(GestureKind::Stretch), "stretch");
  EXPECT_EQ(end_reason_name(EndReason::TrackingLost), "tracking lost");
  GestureEvent e;
  e.phase = GesturePhase::End;
  e.reason = EndReason::Released;
  e.t = 1.5;
  e.has_command = true;
  e.command = parse_command("translate 0.1 0 0");
  EXPECT_EQ(describe(e), "1.5000 end finger-drag right (released): translate 0.1 0 0");
}

// ---- Everyday motion, activity by activity (the mix runs for 12 minutes in GestureAccuracy) --------

TEST(GestureRecognizer, EverydayActivitiesTriggerNothing) {
  const std::pair<test::Activity, const char*> activities[] = {{test::Activity::Desk, "resting on a desk, typing"},
                                                               {test::Activity::Idle, "idle"},
                                                               {test::Activity::Waving, "waving"},
                                                               {test::Activity::Reaching, "reaching"},
                                                               {test::Activity::Talking, "talking with the hands"},
                                                               {test::Activity::Clapping, "clapping"}};
  for (const auto& [activity, name] : activities) {
    test::NonGestureSession session(1.5, 77 + static_cast<int>(activity), activity);
    GestureRecognizer r;
    for (std::size_t i = 0; i < session.frame_count(); ++i)
      for (const GestureEvent& e : r.update(session.frame(i)))
        if (e.acknowledge()) ADD_FAILURE() << name << ": " << describe(e);
  }
}

}  // namespace
}  // namespace semcage::gestures
