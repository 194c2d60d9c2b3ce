#include "semcage/gestures/one_euro_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "semcage/gestures/synthetic_hand.h"

namespace semcage::gestures {
namespace {

// At rest, jitter shrinks by the low-pass factor alpha / (2 - alpha): 2 mm becomes < 0.6 mm at 90 Hz.
TEST(GestureFilter, RemovesJitterAtRest) {
  OneEuroFilter f({1.5, 4.0, 1.0});
  Random rng(7);
  const Eigen::Vector3d p(0.1, 1.2, -0.4);
  double sum2 = 0.0;
  int n = 0;
  for (int i = 0; i < 900; ++i) {
    const Eigen::Vector3d x = p + 0.002 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d y = f.filter(x, i / 90.0);
    if (i > 90) {
      sum2 += (y - p).squaredNorm() / 3.0;
      ++n;
    }
  }
  EXPECT_LT(std::sqrt(sum2 / n), 0.0006);
}

// Moving fast, the cutoff rises: the lag at 2 m/s stays a few centimetres, not the 20 cm of a
// fixed 1.5 Hz low-pass. The speed that drives the cutoff is the paper's (x - x_hat_prev) / dt,
// low-passed: it exceeds the true speed while the estimate lags.
TEST(GestureFilter, FollowsFastMotion) {
  OneEuroFilter f({1.5, 4.0, 1.0});
  double lag = 0.0;
  for (int i = 0; i < 90; ++i) {
    const double t = i / 90.0;
    const Eigen::Vector3d x(2.0 * t, 0, 0);
    lag = (x - f.filter(x, t)).norm();
  }
  EXPECT_LT(lag, 0.04);
  EXPECT_GT(f.velocity().x(), 2.0);
  EXPECT_LT(f.velocity().x(), 4.0);
}

TEST(GestureFilter, FirstSamplePassesAndStaleTimesAreIgnored) {
  OneEuroFilter f;
  const Eigen::Vector3d a(1, 2, 3), b(4, 5, 6);
  EXPECT_EQ(f.filter(a, 1.0), a);
  EXPECT_EQ(f.filter(b, 1.0), a);  // same time: nothing changes
  EXPECT_EQ(f.filter(b, 0.5), a);  // earlier: nothing changes
  f.reset();
  EXPECT_EQ(f.filter(b, 2.0), b);
}

}  // namespace
}  // namespace semcage::gestures
