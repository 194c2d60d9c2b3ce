#include "semcage/gestures/hand.h"

#include <cmath>
#include <numbers>

namespace semcage::gestures {

std::string_view joint_name(int joint) {
  static constexpr std::string_view kNames[kJointCount] = {
      "palm",
      "wrist",
      "thumb metacarpal",
      "thumb proximal",
      "thumb distal",
      "thumb tip",
      "index metacarpal",
      "index proximal",
      "index intermediate",
      "index distal",
      "index tip",
      "middle metacarpal",
      "middle proximal",
      "middle intermediate",
      "middle distal",
      "middle tip",
      "ring metacarpal",
      "ring proximal",
      "ring intermediate",
      "ring distal",
      "ring tip",
      "little metacarpal",
      "little proximal",
      "little intermediate",
      "little distal",
      "little tip",
  };
  return joint >= 0 && joint < kJointCount ? kNames[joint] : std::string_view("joint?");
}

double View::angle_from_centre(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - position;
  const double n = d.norm();
  if (!(n > 0.0)) return std::numbers::pi;
  return std::atan2(forward().cross(d).norm(), forward().dot(d));
}

bool View::contains(const Eigen::Vector3d& p, double margin) const {
  // In the view's frame: -Z forward. A point behind the eye is never inside.
  const Eigen::Vector3d d = orientation.normalized().conjugate() * (p - position);
  if (!(d.z() < 0.0)) return false;
  const double ax = std::atan2(d.x(), -d.z()), ay = std::atan2(d.y(), -d.z());
  return ax >= angle_left + margin && ax <= angle_right - margin && ay >= angle_down + margin &&
         ay <= angle_up - margin;
}

}  // namespace semcage::gestures
