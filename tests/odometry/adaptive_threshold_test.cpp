#include "pidloc/frontend/odometry/adaptive_threshold.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pidloc::odometry {
namespace {

Pose3 translation(double x) {
  Pose3 pose = Pose3::Identity();
  pose.translation().x() = x;
  return pose;
}

TEST(AdaptiveThreshold, StartsAtTheInitialThresholdAndLearnsTheModelError) {
  AdaptiveThreshold threshold(2.0, 0.1, 100.0);
  EXPECT_DOUBLE_EQ(threshold.sigma(), 2.0);
  threshold.update(translation(0.05));  // below min_motion: ignored
  EXPECT_DOUBLE_EQ(threshold.sigma(), 2.0);
  threshold.update(translation(0.5));
  EXPECT_DOUBLE_EQ(threshold.sigma(), std::sqrt((4.0 + 0.25) / 2.0));
}

TEST(AdaptiveThreshold, RotationCountsAsTheChordAtMaxRange) {
  AdaptiveThreshold threshold(2.0, 0.1, 100.0);
  Pose3 turn = Pose3::Identity();
  turn.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(threshold.modelError(turn), 2.0 * 100.0 * std::sin(0.005), 1e-9);
}

}  // namespace
}  // namespace pidloc::odometry
