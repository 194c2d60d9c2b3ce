#include "xr_convert.h"

#include <algorithm>
#include <cmath>

namespace semcage::vr {

double to_seconds(XrTime t) { return static_cast<double>(t) / 1e9; }

gestures::HandFrame to_hand_frame(const XrHandJointLocationsEXT& locations) {
  gestures::HandFrame hand;
  hand.active = locations.isActive == XR_TRUE;
  const std::uint32_t n = std::min<std::uint32_t>(locations.jointCount, gestures::kJointCount);
  for (std::uint32_t k = 0; k < n && locations.jointLocations != nullptr; ++k) {
    const XrHandJointLocationEXT& in = locations.jointLocations[k];
    gestures::JointLocation& out = hand.joints[k];
    out.position = to_eigen(in.pose.position);
    out.orientation = to_eigen(in.pose.orientation);
    out.radius = in.radius;
    out.flags = static_cast<std::uint32_t>(in.locationFlags & gestures::joint_flags::kAll);
  }
  return hand;
}

gestures::View to_view(const XrSpaceLocation& head, std::span<const XrView> eyes) {
  gestures::View v;
  constexpr XrSpaceLocationFlags kValid =
      XR_SPACE_LOCATION_POSITION_VALID_BIT | XR_SPACE_LOCATION_ORIENTATION_VALID_BIT;
  v.valid = (head.locationFlags & kValid) == kValid;
  v.position = to_eigen(head.pose.position);
  v.orientation = to_eigen(head.pose.orientation);
  if (!eyes.empty()) {
    v.angle_left = eyes[0].fov.angleLeft;
    v.angle_right = eyes[0].fov.angleRight;
    v.angle_up = eyes[0].fov.angleUp;
    v.angle_down = eyes[0].fov.angleDown;
    for (const XrView& e : eyes.subspan(1)) {
      v.angle_left = std::min<double>(v.angle_left, e.fov.angleLeft);
      v.angle_right = std::max<double>(v.angle_right, e.fov.angleRight);
      v.angle_up = std::max<double>(v.angle_up, e.fov.angleUp);
      v.angle_down = std::min<double>(v.angle_down, e.fov.angleDown);
    }
  }
  return v;
}

Eigen::Matrix4d placement_matrix(const gestures::ModelPlacement& p) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = p.scale * p.rotation.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = p.translation;
  return m;
}

Eigen::Matrix4d eye_view_matrix(const XrPosef& pose) {
  const Eigen::Matrix3d R = to_eigen(pose.orientation).normalized().toRotationMatrix();
  const Eigen::Vector3d t = to_eigen(pose.position);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = R.transpose();
  m.topRightCorner<3, 1>() = -R.transpose() * t;
  return m;
}

Eigen::Matrix4d projection_from_fov(const XrFovf& fov, double n, double f) {
  const double l = std::tan(fov.angleLeft), r = std::tan(fov.angleRight);
  const double u = std::tan(fov.angleUp), d = std::tan(fov.angleDown);
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 / (r - l);
  P(0, 2) = (r + l) / (r - l);
  P(1, 1) = 2.0 / (u - d);
  P(1, 2) = (u + d) / (u - d);
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = -1.0;
  return P;
}

std::vector<view::Capsule> capsule_hands(const gestures::TrackingFrame& frame,
                                         const gestures::GestureRecognizer& recognizer,
                                         const gestures::ModelPlacement& p, bool flash) {
  using gestures::Side;
  std::vector<view::Capsule> out;
  for (const Side side : {Side::Left, Side::Right}) {
    const gestures::HandFrame& hand = frame.hand(side);
    if (!hand.active) continue;
    const bool engaged = recognizer.active() && (recognizer.active_two_handed() || recognizer.active_hand() == side);
    Rgb color = side == Side::Left ? Rgb{110, 160, 255} : Rgb{255, 165, 90};
    if (engaged) color = flash ? Rgb{255, 255, 255} : Rgb{90, 230, 120};
    auto joint = [&](int k) -> const gestures::JointLocation& { return hand.joints[static_cast<std::size_t>(k)]; };
    auto model = [&](int k) { return p.to_model(joint(k).position).cast<float>().eval(); };
    auto radius = [&](int k) { return static_cast<float>(joint(k).radius / p.scale); };
    for (int k = 1; k < gestures::kJointCount; ++k) {  // the palm joint sits inside the hand
      if (!joint(k).position_valid()) continue;
      const Eigen::Vector3f c = model(k);
      out.push_back({c, c, radius(k), color});
    }
    for (const gestures::Bone& b : gestures::kHandBones) {
      if (!joint(b.from).position_valid() || !joint(b.to).position_valid()) continue;
      out.push_back({model(b.from), model(b.to), 0.8f * std::min(radius(b.from), radius(b.to)), color});
    }
  }
  return out;
}

}  // namespace semcage::vr
