// GravityEstimator on a synthetic drive with known accelerations: exact where the sums
// telescope, restarted by failed frames, and refusing readings whose magnitude is not g.
#include "pidloc/pipeline/gravity_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace pidloc {
namespace {

constexpr double kDt = 0.1;

// A car on a hilly S-bend: speed, heading, roll and pitch all change; poses at 10 Hz, and the
// accelerometer of frame k is R_k^T (a_k + g e_z) with a_k the second difference of positions
// (what a 10 Hz sampled true acceleration telescopes to).
struct Drive {
  std::vector<double> times;
  std::vector<Pose3> poses;
  std::vector<Eigen::Vector3d> specific_force;
};

Drive hillyDrive(int frames) {
  Drive d;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kDt;
    Pose3 pose = Pose3::Identity();
    pose.translation() =
        Eigen::Vector3d(8.0 * t + 0.6 * t * t, 20.0 * std::sin(0.25 * t), 3.0 * std::sin(0.2 * t));
    pose.linear() =
        rotationFromRollPitchYaw(0.04 * std::sin(0.7 * t), -0.06 * std::cos(0.3 * t), 0.5 * t);
    d.times.push_back(t);
    d.poses.push_back(pose);
  }
  for (int k = 0; k < frames; ++k) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    if (k > 0 && k + 1 < frames) {
      a = (d.poses[k + 1].translation() - 2.0 * d.poses[k].translation() +
           d.poses[k - 1].translation()) /
          (kDt * kDt);
    }
    d.specific_force.push_back(d.poses[k].linear().transpose() *
                               (a + Eigen::Vector3d(0, 0, GravityEstimator::kStandardGravity)));
  }
  return d;
}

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
