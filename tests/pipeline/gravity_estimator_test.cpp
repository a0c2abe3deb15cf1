// GravityEstimator on a synthetic drive with known accelerations: exact where the sums
// telescope, restarted by failed frames, and refusing readings whose magnitude is not g.
#include "pidloc/pipeline/gravity_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tests/pipeline/synthetic_drive.h"

namespace pidloc {
namespace {

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return angleBetween(a, b) * 180.0 / M_PI;
}

TEST(GravityEstimator, RemovesTheVehiclesAccelerationExactly) {
  const Drive d = hillyDrive(200);
  GravityEstimator estimator;  // 4 s windows
  int readings = 0;
  double worst_naive = 0.0;
  for (std::size_t k = 0; k < d.poses.size(); ++k) {
    const Pose3 motion = k == 0 ? Pose3::Identity() : Pose3(d.poses[k - 1].inverse() * d.poses[k]);
    const auto reading = estimator.addFrame(d.times[k], d.specific_force[k], motion, true);
    worst_naive =
        std::max(worst_naive, angleDeg(d.specific_force[k], upInBody(d.poses[k].linear())));
    if (!reading) continue;
    ++readings;
    EXPECT_TRUE(reading->accepted);
    EXPECT_NEAR(reading->magnitude, GravityEstimator::kStandardGravity, 1e-7);
    EXPECT_LT(angleDeg(reading->up, upInBody(d.poses[k].linear())), 1e-6) << "frame " << k;
    EXPECT_NEAR(reading->up.norm(), 1.0, 1e-12);
  }
  EXPECT_EQ(readings, 5);       // 19.9 s of drive: windows close at frames 40, 79, 118, 157, 196
  EXPECT_GT(worst_naive, 3.0);  // the raw accelerometer direction alone is degrees off
}

TEST(GravityEstimator, AFailedFrameRestartsTheWindow) {
  const Drive d = hillyDrive(60);
  GravityConfig config;
  config.window_s = 1.0;
  GravityEstimator estimator(config);
  std::vector<std::size_t> at;
  for (std::size_t k = 0; k < d.poses.size(); ++k) {
    const Pose3 motion = k == 0 ? Pose3::Identity() : Pose3(d.poses[k - 1].inverse() * d.poses[k]);
    if (estimator.addFrame(d.times[k], d.specific_force[k], motion, k != 15)) at.push_back(k);
  }
  // Windows close at frames 10, 19 (...), but frame 15 failed: the next closes 1 s after it.
  ASSERT_GE(at.size(), 2u);
  EXPECT_EQ(at[0], 10u);
  EXPECT_EQ(at[1], 25u);
}

TEST(GravityEstimator, DiscardsAReadingWhoseMagnitudeIsNotG) {
  const Drive d = hillyDrive(50);
  GravityEstimator estimator;
  std::optional<GravityReading> reading;
  for (std::size_t k = 0; k < d.poses.size() && !reading; ++k) {
    Pose3 motion = k == 0 ? Pose3::Identity() : Pose3(d.poses[k - 1].inverse() * d.poses[k]);
    if (k == 5) motion.translation().z() += 1.5;  // one registration 1.5 m off, vertically
    reading = estimator.addFrame(d.times[k], d.specific_force[k], motion, true);
  }
  ASSERT_TRUE(reading);  // frame 40 closes the first 4 s window
  EXPECT_FALSE(reading->accepted);
  EXPECT_GT(std::abs(reading->magnitude - GravityEstimator::kStandardGravity), 0.3);
}

TEST(GravityEstimator, RejectsBadConfig) {
  GravityConfig config;
  config.window_s = 0.0;
  EXPECT_THROW(GravityEstimator{config}, std::invalid_argument);
  config = {};
  config.sigma_deg = -1.0;
  EXPECT_THROW(GravityEstimator{config}, std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
