// The VR app's conversions from OpenXR's types (apps/vr/xr_convert.h), and the test runtime's
// script reader (tools/xr_test_runtime/script.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "semcage/core/error.h"
#include "semcage/gestures/synthetic_hand.h"
#include "script.h"
#include "xr_convert.h"

namespace semcage::vr {
namespace {

TEST(XrConvert, HandJointsAreCopiedFieldByField) {
  std::array<XrHandJointLocationEXT, XR_HAND_JOINT_COUNT_EXT> joints{};
  for (int k = 0; k < XR_HAND_JOINT_COUNT_EXT; ++k) {
    auto& j = joints[static_cast<std::size_t>(k)];
    j.pose.position = {0.01f * k, 1.0f + 0.001f * k, -0.3f};
    j.pose.orientation = {0.f, std::sin(0.01f * k), 0.f, std::cos(0.01f * k)};
    j.radius = 0.005f + 0.0001f * k;
    j.locationFlags = static_cast<XrSpaceLocationFlags>(k % 16);
  }
  XrHandJointLocationsEXT locations{XR_TYPE_HAND_JOINT_LOCATIONS_EXT};
  locations.isActive = XR_TRUE;
  locations.jointCount = XR_HAND_JOINT_COUNT_EXT;
  locations.jointLocations = joints.data();
  const gestures::HandFrame h = to_hand_frame(locations);
  EXPECT_TRUE(h.active);
  for (int k = 0; k < XR_HAND_JOINT_COUNT_EXT; ++k) {
    const auto& in = joints[static_cast<std::size_t>(k)];
    const auto& out = h.joints[static_cast<std::size_t>(k)];
    EXPECT_EQ(out.position.x(), double(in.pose.position.x));
    EXPECT_EQ(out.position.y(), double(in.pose.position.y));
    EXPECT_EQ(out.position.z(), double(in.pose.position.z));
    EXPECT_EQ(out.orientation.x(), double(in.pose.orientation.x));
    EXPECT_EQ(out.orientation.y(), double(in.pose.orientation.y));
    EXPECT_EQ(out.orientation.z(), double(in.pose.orientation.z));
    EXPECT_EQ(out.orientation.w(), double(in.pose.orientation.w));
    EXPECT_EQ(out.radius, double(in.radius));
    EXPECT_EQ(out.flags, static_cast<std::uint32_t>(in.locationFlags));
  }
  // XR's joint order is the gesture library's.
  static_assert(XR_HAND_JOINT_INDEX_TIP_EXT == static_cast<int>(gestures::HandJoint::IndexTip));
  static_assert(XR_HAND_JOINT_LITTLE_TIP_EXT == static_cast<int>(gestures::HandJoint::LittleTip));
  static_assert(XR_HAND_JOINT_COUNT_EXT == gestures::kJointCount);
  locations.isActive = XR_FALSE;
  EXPECT_FALSE(to_hand_frame(locations).active);
}

TEST(XrConvert, TheViewIsTheHeadWithBothEyesFieldOfView) {
  XrSpaceLocation head{XR_TYPE_SPACE_LOCATION};
  head.pose.position = {0.f, 1.6f, 0.f};
  head.pose.orientation = {0.f, 0.f, 0.f, 1.f};
  head.locationFlags = XR_SPACE_LOCATION_POSITION_VALID_BIT | XR_SPACE_LOCATION_ORIENTATION_VALID_BIT;
  XrView eyes[2] = {{XR_TYPE_VIEW}, {XR_TYPE_VIEW}};
  eyes[0].fov = {-0.9f, 0.7f, 0.8f, -0.85f};
  eyes[1].fov = {-0.7f, 0.9f, 0.75f, -0.8f};
  const gestures::View v = to_view(head, eyes);
  EXPECT_TRUE(v.valid);
  EXPECT_EQ(v.position.y(), double(1.6f));
  EXPECT_EQ(v.angle_left, double(-0.9f));
  EXPECT_EQ(v.angle_right, double(0.9f));
  EXPECT_EQ(v.angle_up, double(0.8f));
  EXPECT_EQ(v.angle_down, double(-0.85f));
  head.locationFlags = XR_SPACE_LOCATION_ORIENTATION_VALID_BIT;
  EXPECT_FALSE(to_view(head, eyes).valid);
}

TEST(XrConvert, TheProjectionMapsTheFrustumEdgesToTheClipBox) {
  const XrFovf fov{-0.8f, 0.6f, 0.7f, -0.5f};
  const Eigen::Matrix4d P = projection_from_fov(fov, 0.05, 100.0);
  auto ndc = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector4d c = P * p.homogeneous();
    return Eigen::Vector3d(c.head<3>() / c.w());
  };
  const double z = -2.0;
  EXPECT_NEAR(ndc({std::tan(-0.8) * -z, 0, z}).x(), -1.0, 1e-6);
  EXPECT_NEAR(ndc({std::tan(0.6) * -z, 0, z}).x(), 1.0, 1e-6);
  EXPECT_NEAR(ndc({0, std::tan(0.7) * -z, z}).y(), 1.0, 1e-6);
  EXPECT_NEAR(ndc({0, std::tan(-0.5) * -z, z}).y(), -1.0, 1e-6);
  EXPECT_NEAR(ndc({0, 0, -0.05}).z(), -1.0, 1e-9);
  EXPECT_NEAR(ndc({0, 0, -100.0}).z(), 1.0, 1e-9);
}

TEST(XrConvert, TheEyeViewUndoesTheEyePose) {
  XrPosef pose;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1, 0.2).normalized()));
  pose.orientation = {float(q.x()), float(q.y()), float(q.z()), float(q.w())};
  pose.position = {0.1f, 1.5f, -0.2f};
  const Eigen::Matrix4d V = eye_view_matrix(pose);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = to_eigen(pose.orientation).normalized().toRotationMatrix();
  M.topRightCorner<3, 1>() = to_eigen(pose.position);
  EXPECT_TRUE((V * M).isApprox(Eigen::Matrix4d::Identity(), 1e-6));
  // The placement: world = s R m + t.
  gestures::ModelPlacement p;
  p.scale = 0.2;
  p.rotation = q;
  p.translation = Eigen::Vector3d(0.1, 1.2, -0.5);
  const Eigen::Vector3d m(0.3, -0.4, 2.0);
  EXPECT_TRUE((placement_matrix(p) * m.homogeneous()).head<3>().isApprox(p.to_world(m), 1e-12));
}

TEST(XrConvert, CapsuleHandsHaveASpherePerJointAndACapsulePerBone) {
  gestures::TrackingFrame f;
  f.t = 1.0;
  f.right = gestures::synthesize_hand(gestures::open_hand(), gestures::Side::Right);
  gestures::GestureRecognizer r;
  gestures::ModelPlacement p;
  p.scale = 0.5;
  auto c = capsule_hands(f, r, p, false);
  ASSERT_EQ(c.size(), std::size_t(gestures::kJointCount - 1 + gestures::kHandBoneCount));
  EXPECT_EQ(c.front().color[0], 255);  // right: orange
  EXPECT_FLOAT_EQ(c.front().radius, float(f.right.joints[1].radius / 0.5));
  f.right.joints[static_cast<std::size_t>(gestures::HandJoint::IndexTip)].flags = 0;
  EXPECT_EQ(capsule_hands(f, r, p, false).size(), c.size() - 2);  // its sphere and its bone
  f.right.active = false;
  EXPECT_TRUE(capsule_hands(f, r, p, false).empty());
}

TEST(XrConvert, TimesAreNanoseconds) {
  EXPECT_EQ(to_seconds(1500000000), 1.5);
  const double t = 1.0 + 37.0 / 90.0;
  const double exact = static_cast<double>(std::llround(t * 1e9)) / 1e9;
  EXPECT_EQ(to_seconds(std::llround(exact * 1e9)), exact);
}

}  // namespace
}  // namespace semcage::vr

namespace semcage::xr_test {
namespace {

Script read(const std::string& text) {
  std::istringstream in(text);
  return read_script(in, "test.xrscript", ".");
}

TEST(XrTestRuntimeScript, Defaults) {
  const Script s = read("semcage-xr-script 1\nframes 10\n");
  EXPECT_EQ(s.scripted_frames(), 10);
  ASSERT_EQ(s.timeline.size(), 2u);
  EXPECT_EQ(s.timeline[0].frame, 0);
  EXPECT_EQ(s.timeline[0].state, "focused");
  EXPECT_EQ(s.timeline[1].frame, 10);
  EXPECT_EQ(s.timeline[1].state, "stopping");
  EXPECT_TRUE(s.hmd);
  EXPECT_TRUE(s.readback);
}

TEST(XrTestRuntimeScript, TimelineAndOptions) {
  const Script s = read(
      "# a comment\nsemcage-xr-script 1\nframes 8\neye-size 64 48\nat END stopping\nat 0 synchronized\n"
      "at 2 focused  # comment\nwithout XR_MNDX_egl_enable\nno-hmd\nhand-tracking off\nreadback off\n");
  ASSERT_EQ(s.timeline.size(), 3u);
  EXPECT_EQ(s.timeline[0].state, "synchronized");
  EXPECT_EQ(s.timeline[1].frame, 2);
  EXPECT_EQ(s.timeline[2].frame, 8);
  EXPECT_EQ(s.eye_width, 64);
  EXPECT_EQ(s.eye_height, 48);
  ASSERT_EQ(s.without.size(), 1u);
  EXPECT_FALSE(s.hmd);
  EXPECT_FALSE(s.hand_tracking);
  EXPECT_FALSE(s.readback);
}

TEST(XrTestRuntimeScript, ErrorsNameTheLine) {
  auto error = [](const std::string& text) {
    try {
      read(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("semcage-hands 1\n").find("test.xrscript:1: expected the header"), std::string::npos);
  EXPECT_NE(error("semcage-xr-script 1\nat 3 flying\n").find("test.xrscript:2: unknown state 'flying'"),
            std::string::npos);
  EXPECT_NE(error("semcage-xr-script 1\n\neye-size 0 10\n").find("test.xrscript:3:"), std::string::npos);
  EXPECT_NE(error("semcage-xr-script 1\nteleport\n").find("unknown directive 'teleport'"), std::string::npos);
  EXPECT_NE(error("").find("empty"), std::string::npos);
}

}  // namespace
}  // namespace semcage::xr_test
