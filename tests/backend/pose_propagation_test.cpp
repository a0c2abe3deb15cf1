#include "pidloc/backend/pose_propagation.h"

#include <gtest/gtest.h>

#include <random>

namespace pidloc {
namespace {

Pose3 randomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = n(rng) * (i < 3 ? 5.0 : 1.0);
  return retract(Pose3::Identity(), xi);
}

TEST(PosePropagation, ComposeJacobiansMatchNumericDerivatives) {
  std::mt19937 rng(30);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 a = randomPose(rng), b = randomPose(rng);
    Matrix6d d_a, d_b;
    composeJacobians(a, b, &d_a, &d_b);
    const double h = 1e-6;
    Matrix6d n_a, n_b;
    for (int i = 0; i < 6; ++i) {
      Vector6d d = Vector6d::Zero();
      d(i) = h;
      n_a.col(i) = (localCoordinates(a * b, retract(a, d) * b) -
                    localCoordinates(a * b, retract(a, -d) * b)) /
                   (2 * h);
      n_b.col(i) = (localCoordinates(a * b, a * retract(b, d)) -
                    localCoordinates(a * b, a * retract(b, -d))) /
                   (2 * h);
    }
    EXPECT_LT((d_a - n_a).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((d_b - n_b).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(PosePropagation, CovarianceGrowsAsItShould) {
  PoseWithCovariance a, step;
  a.covariance = Matrix6d::Identity() * 1e-4;
  step.pose.translation() = Eigen::Vector3d(10.0, 0.0, 0.0);
  step.covariance = Matrix6d::Identity() * 1e-6;
  const PoseWithCovariance c = compose(a, step);
  EXPECT_TRUE(c.pose.translation().isApprox(Eigen::Vector3d(10.0, 0.0, 0.0)));
  // A yaw uncertainty of 1e-2 rad at 10 m gives 1e-2 m^2 of lateral variance.
  EXPECT_NEAR(c.covariance(1, 1), 1e-4 + 100.0 * 1e-4 + 1e-6, 1e-12);
  EXPECT_NEAR(c.covariance(0, 0), 1e-4 + 1e-6, 1e-12);
}

}  // namespace
}  // namespace pidloc
