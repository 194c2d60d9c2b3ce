#pragma once
// The 1€ filter: G. Casiez, N. Roussel, D. Vogel, "1€ Filter: A Simple Speed-based Low-pass
// Filter for Noisy Input in Interactive Systems", CHI 2012, pp. 2527-2530.
//
// A first-order low-pass filter whose cutoff rises with the signal's speed: at rest the cutoff
// is low and jitter is removed; when the hand moves fast the cutoff rises and lag drops. The
// speed is itself the derivative of the input, low-passed at a fixed cutoff d_cutoff:
//
//   alpha(fc, dt) = 1 / (1 + 1 / (2 pi fc dt))
//   dx_hat = lowpass(alpha(d_cutoff, dt), (x - x_hat_prev) / dt, dx_hat_prev)
//   fc     = min_cutoff + beta * |dx_hat|
//   x_hat  = lowpass(alpha(fc, dt), x, x_hat_prev)
//
// Here the signal is a 3D point and |dx_hat| its speed (the paper filters each scalar on its
// own): one cutoff for all three coordinates keeps the filter independent of the axes, so a
// hand moving diagonally is filtered like one moving along x. Timestamps come with each sample,
// so irregular frame times (and dropped frames) are handled as the paper intends.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace semcage::gestures {

/// The filter's three parameters, as the paper names them.
struct OneEuroParameters {
  double min_cutoff = 1.5;  ///< Hz: the cutoff at rest (lower: less jitter, more lag when slow)
  double beta = 4.0;        ///< Hz per (m/s): how fast the cutoff rises with speed
  double d_cutoff = 1.0;    ///< Hz: the cutoff of the speed estimate
};

/// The 1€ filter on a 3D point. Never allocates.
class OneEuroFilter {
public:
  OneEuroFilter() = default;
  explicit OneEuroFilter(const OneEuroParameters& p) : p_(p) {}

  void set_parameters(const OneEuroParameters& p) { p_ = p; }
  /// Forgets the past: the next sample is passed through unchanged.
  void reset() { initialised_ = false; }
  bool initialised() const { return initialised_; }

  /// Filters sample x (metres) taken at time t (seconds). A sample whose t is not after the
  /// previous one changes nothing and returns the current estimate.
  const Eigen::Vector3d& filter(const Eigen::Vector3d& x, double t);

  const Eigen::Vector3d& value() const { return x_; }      ///< the current estimate
  const Eigen::Vector3d& velocity() const { return dx_; }  ///< m/s, low-passed at d_cutoff
  double last_time() const { return t_; }                  ///< s, the last sample's

  /// The smoothing factor of a first-order low-pass filter with cutoff fc (Hz) sampled every dt (s).
  static double alpha(double cutoff, double dt);

private:
  OneEuroParameters p_;
  bool initialised_ = false;
  double t_ = 0.0;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dx_ = Eigen::Vector3d::Zero();
};

/// The 1€ filter on an orientation (an extension of the paper's scheme to rotations): the
/// speed is the angular speed (rad/s) of the incoming quaternions, low-passed at d_cutoff; the
/// estimate moves towards each sample by slerp with the adaptive smoothing factor. `beta` is in
/// Hz per (rad/s). Never allocates.
class OneEuroRotationFilter {
public:
  OneEuroRotationFilter() = default;
  explicit OneEuroRotationFilter(const OneEuroParameters& p) : p_(p) {}

  void set_parameters(const OneEuroParameters& p) { p_ = p; }
  /// Forgets the past: the next sample is passed through unchanged.
  void reset() { initialised_ = false; }
  bool initialised() const { return initialised_; }

  /// Filters the unit quaternion q taken at time t (s); q and -q are the same rotation.
  const Eigen::Quaterniond& filter(const Eigen::Quaterniond& q, double t);
  const Eigen::Quaterniond& value() const { return q_; }  ///< the current estimate
  double angular_speed() const { return w_.norm(); }      ///< rad/s, low-passed at d_cutoff

private:
  OneEuroParameters p_;
  bool initialised_ = false;
  double t_ = 0.0;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_ = Eigen::Vector3d::Zero();  ///< rad/s
};

}  // namespace semcage::gestures
