#include "semcage/view/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace semcage::view {

Eigen::Vector3d OrbitCamera::eye() const {
  const Eigen::Vector3d dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  return target + distance * dir;
}

Eigen::Matrix4d OrbitCamera::view() const {
  const Eigen::Vector3d e = eye();
  const Eigen::Vector3d f = (target - e).normalized();
  const Eigen::Vector3d r = f.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d u = r.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(e);
  m(1, 3) = -u.dot(e);
  m(2, 3) = f.dot(e);
  return m;
}

Eigen::Matrix4d OrbitCamera::projection(double aspect) const {
  const double n = near_ratio * distance, fz = 100.0 * distance;
  const double t = 1.0 / std::tan(fov_y / 2);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (fz + n) / (n - fz);
  p(2, 3) = 2 * fz * n / (n - fz);
  p(3, 2) = -1;
  return p;
}

void OrbitCamera::orbit(double d_yaw, double d_pitch) {
  yaw += d_yaw;
  const double limit = std::numbers::pi / 2 - 1e-3;
  pitch = std::clamp(pitch + d_pitch, -limit, limit);
}

void OrbitCamera::pan(double dx, double dy, double height) {
  target += drag_translation(view(), fov_y, height, distance, -dx, -dy, false);
}

void OrbitCamera::zoom(double factor) { distance = std::max(distance * factor, 1e-9); }

void OrbitCamera::frame(const MatrixX3d& P) {
  if (P.rows() == 0) return;
  const Eigen::Vector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  target = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-9);
  distance = radius / std::sin(fov_y / 2) * 1.05;
}

Ray pixel_ray(const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection, double x, double y, double width,
              double height) {
  const double nx = 2.0 * x / width - 1.0, ny = 1.0 - 2.0 * y / height;
  const Eigen::Matrix4d inv = (projection * view).inverse();
  Eigen::Vector4d a = inv * Eigen::Vector4d(nx, ny, -1.0, 1.0), b = inv * Eigen::Vector4d(nx, ny, 1.0, 1.0);
  a /= a.w();
  b /= b.w();
  return {a.head<3>(), (b - a).head<3>().normalized()};
}

Eigen::Vector3d drag_translation(const Eigen::Matrix4d& view, double fov_y, double height, double depth, double dx,
                                 double dy, bool along_depth) {
  const Eigen::Matrix3d R = view.block<3, 3>(0, 0);  // rows: right, up, back
  const double world_per_pixel = 2.0 * depth * std::tan(fov_y / 2) / std::max(height, 1.0);
  if (along_depth) return -R.row(2).transpose() * (-dy * world_per_pixel);
  return (R.row(0).transpose() * dx - R.row(1).transpose() * dy) * world_per_pixel;
}

Eigen::Vector3d trackball_vector(const Eigen::Matrix4d& view, double x, double y, double width, double height) {
  const double s = std::min(width, height);
  Eigen::Vector3d v((2.0 * x - width) / s, (height - 2.0 * y) / s, 0.0);
  const double d2 = v.head<2>().squaredNorm();
  if (d2 <= 1.0)
    v.z() = std::sqrt(1.0 - d2);
  else
    v.head<2>() /= std::sqrt(d2);
  // eye space -> world space
  return view.block<3, 3>(0, 0).transpose() * v;
}

std::optional<std::pair<int, double>> ray_mesh(const Ray& ray, const MatrixX3d& V, const MatrixX3i& F) {
  std::optional<std::pair<int, double>> best;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d e1 = b - a, e2 = c - a, p = ray.direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-300) continue;
    const Eigen::Vector3d s = ray.origin - a;
    const double u = s.dot(p) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = ray.direction.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = e2.dot(q) / det;
    if (t > 0.0 && (!best || t < best->second)) best = {{static_cast<int>(f), t}};
  }
  return best;
}

Pick pick(const Ray& ray, const MatrixX3d& C, double radius, const MatrixX3d& V, const MatrixX3i& F) {
  Pick out;
  const auto surface = ray_mesh(ray, V, F);
  double best = surface ? surface->second : std::numeric_limits<double>::infinity();
  if (surface) out = {Pick::Kind::Face, surface->first, surface->second};
  for (Eigen::Index j = 0; j < C.rows(); ++j) {
    const Eigen::Vector3d oc = C.row(j).transpose() - ray.origin;
    const double along = oc.dot(ray.direction);
    const double d2 = oc.squaredNorm() - along * along;
    if (d2 > radius * radius) continue;
    const double t = along - std::sqrt(radius * radius - d2);
    if (t > 0.0 && t < best) {
      best = t;
      out = {Pick::Kind::Point, static_cast<int>(j), t};
    }
  }
  return out;
}

bool occluded(const Eigen::Vector3d& eye, const Eigen::Vector3d& point, double margin, const MatrixX3d& V,
              const MatrixX3i& F) {
  const Eigen::Vector3d d = point - eye;
  const double len = d.norm();
  if (len <= margin) return false;
  const auto hit = ray_mesh({eye, d / len}, V, F);
  return hit && hit->second < len - margin;
}

Hover hover_target(const Ray& ray, const EditSession& session, double radius) {
  const MatrixX3d none(0, 3);
  const Pick p = pick(ray, session.view().control_points_visible ? session.cage_positions() : none, radius,
                      session.deformed_vertices(), session.rest_mesh().F);
  if (p.kind == Pick::Kind::Point) return {Hover::Kind::Point, p.index};
  if (p.kind != Pick::Kind::Face) return {};
  int part = -1;
  for (const int q : session.parts().parts_at_level(session.level())) {
    const auto& tris = session.parts().parts[static_cast<std::size_t>(q)].triangles;
    if (std::binary_search(tris.begin(), tris.end(), p.index)) part = q;  // last wins, as drawn
  }
  return part >= 0 ? Hover{Hover::Kind::Part, part} : Hover{};
}

}  // namespace semcage::view
