// Hand shape features (gestures/hand_features.h) and the synthetic hands they are tested on
// (gestures/synthetic_hand.h): curls read back from posed hands of both sides, any size and any
// orientation; the palm normal; hysteresis; runtimes without orientations; and the generator's
// own contract (XR order and conventions, mirror symmetry, determinism, dropouts).

#include "semcage/gestures/hand_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "semcage/gestures/synthetic_hand.h"

namespace semcage::gestures {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

HandFeatures features_of(const HandPose& pose, Side side, int frames = 1) {
  HandTracker tracker(side);
  const HandFrame f = synthesize_hand(pose, side);
  for (int i = 0; i < frames; ++i) tracker.update(f, i / 90.0);
  return tracker.features();
}

Quaterniond random_orientation(Random& rng) { return palm_orientation(rng.unit_vector(), rng.unit_vector()); }

TEST(GestureFeatures, CurlReadsBackThePosedCurlForBothHandsAnySizeAndOrientation) {
  Random rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    HandPose p;
    p.palm_orientation = random_orientation(rng);
    p.palm_position = Vector3d(rng.uniform(-0.3, 0.3), rng.uniform(0.8, 1.6), rng.uniform(-0.6, -0.2));
    p.scale = rng.uniform(0.8, 1.2);
    for (std::size_t k = 0; k < 5; ++k) {
      p.curl[k] = rng.uniform(0.0, 1.0);
      p.spread[k] = rng.uniform(-0.05, 0.2);
    }
    for (const Side side : {Side::Left, Side::Right}) {
      const HandFeatures f = features_of(p, side);
      ASSERT_TRUE(f.present);
      for (std::size_t k = 1; k < 5; ++k) {
        EXPECT_TRUE(f.fingers[k].known);
        // Spread is removed from the MCP angle; what is left is the posed flexion.
        EXPECT_NEAR(f.fingers[k].curl, p.curl[k], 0.03) << "finger " << k << " trial " << trial;
      }
      EXPECT_NEAR(f.fingers[0].curl, p.curl[0], 0.03) << "thumb, trial " << trial;
      EXPECT_NEAR(f.grab, 0.25 * (p.curl[1] + p.curl[2] + p.curl[3] + p.curl[4]), 0.03);
    }
  }
}

TEST(GestureFeatures, PoseStatesOfTheCommonPoses) {
  for (const Side side : {Side::Left, Side::Right}) {
    EXPECT_TRUE(features_of(open_hand(), side).open);
    EXPECT_FALSE(features_of(open_hand(), side).fist);
    EXPECT_TRUE(features_of(fist(), side).fist);
    EXPECT_FALSE(features_of(fist(), side).open);
    EXPECT_TRUE(features_of(pointing_hand(), side).pointing);
    const HandFeatures relaxed = features_of(relaxed_hand(), side);
    EXPECT_FALSE(relaxed.open || relaxed.fist || relaxed.pointing || relaxed.pinching);
    EXPECT_LT(features_of(pinching_hand(), side).pinch_distance, 0.015);
    EXPECT_GT(relaxed.pinch_distance, 0.05);
  }
}

// The normal out of the palm, from joint positions, agrees with the palm orientation's -Y, for
// both hands: the left is the right's mirror image, not a copy.
TEST(GestureFeatures, PalmNormalPointsOutOfThePalmOfEitherHand) {
  Random rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    HandPose p = open_hand();
    p.palm_orientation = random_orientation(rng);
    for (const Side side : {Side::Left, Side::Right}) {
      const HandFeatures f = features_of(p, side);
      const Vector3d expected = p.palm_orientation * Vector3d(0, -1, 0);
      EXPECT_GT(f.palm_normal.dot(expected), std::cos(8 * kDeg)) << trial;
      EXPECT_GT(f.direction.dot(p.palm_orientation * Vector3d(0, 0, -1)), std::cos(5 * kDeg)) << trial;
    }
  }
  // Identity: flat, palm down.
  EXPECT_TRUE(features_of(open_hand(), Side::Left).palm_down);
  EXPECT_TRUE(features_of(open_hand(), Side::Right).palm_down);
}

// A curl hovering around one threshold does not make the state chatter: it switches once on
// the way in (below enter) and once on the way out (above leave).
TEST(GestureFeatures, StatesSwitchWithHysteresis) {
  const GestureOptions o;
  HandTracker tracker(Side::Right);
  int switches = 0;
  bool last = false;
  for (int i = 0; i < 600; ++i) {
    HandPose p = open_hand();
    // Down to 0.2 and back up to 0.45, with a wobble of +-0.04 around each value.
    const double base = i < 300 ? 0.45 - 0.25 * i / 300.0 : 0.2 + 0.25 * (i - 300) / 300.0;
    for (std::size_t k = 1; k < 5; ++k) p.curl[k] = base + 0.04 * std::sin(i * 1.7);
    tracker.update(synthesize_hand(p, Side::Right), i / 90.0);
    const bool ext = tracker.features().fingers[2].extended;
    switches += ext != last;
    last = ext;
  }
  EXPECT_EQ(switches, 2);
  EXPECT_LT(o.finger_extended.enter, o.finger_extended.leave);
}

// Runtimes that give no orientations: the shape comes out the same from positions alone.
TEST(GestureFeatures, WorkWithoutJointOrientations) {
  Random rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    HandPose p;
    p.palm_orientation = random_orientation(rng);
    for (double& c : p.curl) c = rng.uniform(0.0, 1.0);
    for (const Side side : {Side::Left, Side::Right}) {
      HandFrame f = synthesize_hand(p, side);
      for (JointLocation& j : f.joints) j.flags &= ~joint_flags::kOrientationValid;
      HandTracker tracker(side);
      tracker.update(f, 0.0);
      const HandFeatures& a = tracker.features();
      const HandFeatures b = features_of(p, side);
      for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(a.fingers[k].curl, b.fingers[k].curl, 1e-6);
      EXPECT_GT(a.palm_normal.dot(b.palm_normal), 0.999);
      EXPECT_FALSE(a.orientation_known);
    }
  }
}

// The filter keeps the shape of a hand that turns fast: in the palm's frame a turning hand's
// fingers do not move, so they do not seem to bend.
TEST(GestureFeatures, ATurningOpenHandStaysOpen) {
  HandTracker tracker(Side::Right);
  for (int i = 0; i < 180; ++i) {
    HandPose p = open_hand();
    const double a = 3.0 * i / 90.0;  // 3 rad/s
    p.palm_orientation = Quaterniond(Eigen::AngleAxisd(a, Vector3d(0.3, 1, 0.2).normalized()));
    p.palm_position = Vector3d(0.1 * std::sin(a), 1.3, -0.4);
    tracker.update(synthesize_hand(p, Side::Right), i / 90.0);
    if (i > 5) {
      ASSERT_TRUE(tracker.features().open) << i;
      for (std::size_t k = 1; k < 5; ++k) EXPECT_LT(tracker.features().fingers[k].curl, 0.15) << i;
    }
  }
}

// Invalid joints, the palm and wrist disagreeing, a hand lost: the features say so.
TEST(GestureFeatures, UnknownJointsAndLostHands) {
  HandTracker tracker(Side::Right);
  HandFrame f = synthesize_hand(open_hand(), Side::Right);
  tracker.update(f, 0.0);
  EXPECT_TRUE(tracker.features().fingers[1].known);
  // The index tip invalid for longer than joint_hold: the index is unknown, its state kept.
  HandFrame g = f;
  g[HandJoint::IndexTip].flags = 0;
  g[HandJoint::IndexTip].position = Vector3d(5, 5, 5);
  for (int i = 1; i <= 20; ++i) tracker.update(g, i / 90.0);
  EXPECT_FALSE(tracker.features().fingers[1].known);
  EXPECT_TRUE(tracker.features().fingers[1].extended);
  EXPECT_FALSE(tracker.features().pinch_known);
  // No wrist and no palm: no hand.
  g[HandJoint::Wrist].flags = g[HandJoint::Palm].flags = 0;
  tracker.update(g, 21 / 90.0);
  EXPECT_FALSE(tracker.features().present);
  EXPECT_NEAR(tracker.features().lost_for, 1 / 90.0, 1e-9);
  // Back after a second: a new track.
  tracker.update(f, 1.5);
  EXPECT_TRUE(tracker.features().present);
  EXPECT_TRUE(tracker.features().discontinuity);
}

// ---- The synthetic hand generator ------------------------------------------------------------------

TEST(GestureSynthetic, JointsFollowTheXrConventions) {
  for (const Side side : {Side::Left, Side::Right}) {
    HandPose p = open_hand();
    p.palm_orientation = palm_orientation(Vector3d(0.2, -1, 0.1), Vector3d(0.1, 0, -1));
    const HandFrame h = synthesize_hand(p, side);
    ASSERT_TRUE(h.active);
    EXPECT_LT((h[HandJoint::Palm].position - p.palm_position).norm(), 1e-12);
    for (int f = 0; f < kFingerCount; ++f) {
      const Finger finger = static_cast<Finger>(f);
      for (int k = 0; k + 1 < finger_joint_count(finger); ++k) {
        const JointLocation& a = h.joints[static_cast<std::size_t>(finger_joint(finger, k))];
        const JointLocation& b = h.joints[static_cast<std::size_t>(finger_joint(finger, k + 1))];
        EXPECT_EQ(a.flags, joint_flags::kAll);
        // +Z of a joint points from the next joint back to it, along the bone.
        const Vector3d z = a.orientation * Vector3d::UnitZ();
        EXPECT_GT(z.dot((a.position - b.position).normalized()), 0.999)
            << joint_name(index_of(finger_joint(finger, k)));
        EXPECT_GT(a.radius, 0.005);
      }
    }
  }
  EXPECT_EQ(joint_name(index_of(HandJoint::ThumbTip)), "thumb tip");
  EXPECT_EQ(joint_name(25), "little tip");
  EXPECT_EQ(joint_name(26), "joint?");
}

TEST(GestureSynthetic, TheLeftHandMirrorsTheRight) {
  HandPose p = relaxed_hand();
  const HandFrame l = synthesize_hand(p, Side::Left), r = synthesize_hand(p, Side::Right);
  for (int j = 0; j < kJointCount; ++j) {
    const Vector3d a = l.joints[static_cast<std::size_t>(j)].position - p.palm_position;
    const Vector3d b = r.joints[static_cast<std::size_t>(j)].position - p.palm_position;
    EXPECT_LT((a - Vector3d(-b.x(), b.y(), b.z())).norm(), 1e-12) << joint_name(j);
  }
  // The thumb is on the -X side of a right hand held palm down (XR: +X = Y x Z).
  EXPECT_LT(r[HandJoint::ThumbTip].position.x(), r[HandJoint::LittleTip].position.x());
}

TEST(GestureSynthetic, BoneLengthsDoNotChangeWithCurl) {
  auto length = [](const HandFrame& h, HandJoint a, HandJoint b) { return (h[a].position - h[b].position).norm(); };
  HandPose a = open_hand(), b = fist();
  const HandFrame ha = synthesize_hand(a, Side::Right), hb = synthesize_hand(b, Side::Right);
  for (int f = 1; f < kFingerCount; ++f)
    for (int k = 0; k < 4; ++k) {
      const HandJoint j0 = finger_joint(static_cast<Finger>(f), k), j1 = finger_joint(static_cast<Finger>(f), k + 1);
      EXPECT_NEAR(length(ha, j0, j1), length(hb, j0, j1), 1e-12);
    }
}

TEST(GestureSynthetic, NoiseAndDropoutsAreDeterministic) {
  TrackingNoise n;
  n.position_sigma = 0.002;
  n.joint_dropout = 0.05;
  n.hand_dropout = 0.05;
  TrackingSimulator s1(n, 42), s2(n, 42);
  int inactive = 0, invalid = 0;
  for (int i = 0; i < 500; ++i) {
    HandFrame a = synthesize_hand(open_hand(), Side::Right), b = a;
    s1.apply(a, Side::Right);
    s2.apply(b, Side::Right);
    ASSERT_EQ(a.active, b.active);
    for (int j = 0; j < kJointCount; ++j) {
      ASSERT_EQ(a.joints[static_cast<std::size_t>(j)].position, b.joints[static_cast<std::size_t>(j)].position);
      invalid += a.active && a.joints[static_cast<std::size_t>(j)].flags == 0;
    }
    inactive += !a.active;
  }
  EXPECT_GT(inactive, 30);
  EXPECT_GT(invalid, 300);
}

TEST(GestureSynthetic, PoseTracksEaseBetweenKeys) {
  HandPose a, b;
  b.palm_position = a.palm_position + Vector3d(0.2, 0, 0);
  PoseTrack track(a);
  track.hold(0.5).move_to(b, 1.0);
  EXPECT_DOUBLE_EQ(track.duration(), 1.5);
  EXPECT_EQ(track.at(0.25).palm_position, a.palm_position);
  EXPECT_NEAR(track.at(1.0).palm_position.x(), a.palm_position.x() + 0.1, 1e-12);  // halfway
  EXPECT_EQ(track.at(9.0).palm_position, b.palm_position);
  EXPECT_DOUBLE_EQ(minimum_jerk(0.0), 0.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(1.0), 1.0);
  Random r(1);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 20000; ++i) {
    const double x = r.normal();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.03);
  EXPECT_NEAR(sum2 / 20000, 1.0, 0.03);
}

}  // namespace
}  // namespace semcage::gestures
