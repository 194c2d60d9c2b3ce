// The 1€ filter (Casiez, Roussel, Vogel, CHI 2012); see one_euro_filter.h.

#include "gestures/one_euro_filter.h"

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

}  // namespace semcage::gestures
