// The 1€ filter (Casiez, Roussel, Vogel, CHI 2012); see one_euro_filter.h.

#include "semcage/gestures/one_euro_filter.h"

#include <cmath>
#include <numbers>

namespace semcage::gestures {

double OneEuroFilter::alpha(double cutoff, double dt) {
  const double r = 2.0 * std::numbers::pi * cutoff * dt;
  return r / (r + 1.0);
}

const Eigen::Vector3d& OneEuroFilter::filter(const Eigen::Vector3d& x, double t) {
  if (!initialised_) {
    initialised_ = true;
    t_ = t;
    x_ = x;
    dx_.setZero();
    return x_;
  }
  const double dt = t - t_;
  if (!(dt > 0.0)) return x_;
  const Eigen::Vector3d dx = (x - x_) / dt;
  dx_ += alpha(p_.d_cutoff, dt) * (dx - dx_);
  const double cutoff = p_.min_cutoff + p_.beta * dx_.norm();
  x_ += alpha(cutoff, dt) * (x - x_);
  t_ = t;
  return x_;
}

const Eigen::Quaterniond& OneEuroRotationFilter::filter(const Eigen::Quaterniond& q_in, double t) {
  Eigen::Quaterniond q = q_in.normalized();
  if (!initialised_) {
    initialised_ = true;
    t_ = t;
    q_ = q;
    w_.setZero();
    return q_;
  }
  const double dt = t - t_;
  if (!(dt > 0.0)) return q_;
  if (q.dot(q_) < 0.0) q.coeffs() = -q.coeffs();  // the nearer of q and -q
  // The angular velocity as a vector (axis x angle / dt), low-passed as a vector so that jitter,
  // which points every way, averages out instead of adding up.
  const Eigen::AngleAxisd step(q * q_.conjugate());
  const Eigen::Vector3d w = step.axis() * (step.angle() / dt);
  if (std::isfinite(w.x()) && std::isfinite(w.y()) && std::isfinite(w.z()))
    w_ += OneEuroFilter::alpha(p_.d_cutoff, dt) * (w - w_);
  const double cutoff = p_.min_cutoff + p_.beta * w_.norm();
  q_ = q_.slerp(OneEuroFilter::alpha(cutoff, dt), q).normalized();
  t_ = t;
  return q_;
}

}  // namespace semcage::gestures
