#include "pidloc/geometry/lie.h"

#include <gtest/gtest.h>

#include <random>

namespace pidloc {
namespace {

Eigen::Vector3d randomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(So3, ExpLogRoundTripIncludingSmallAndLargeAngles) {
  std::mt19937 rng(1);
  for (double scale : {1e-9, 1e-4, 0.5, 1.5}) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d w = randomVector(rng, scale);
      EXPECT_LT((logSO3(expSO3(w)) - w).norm(), 1e-10 + 1e-9 * w.norm());
      EXPECT_TRUE(isRotation(expSO3(w), 1e-12));
    }
  }
  const Eigen::Vector3d near_pi(0.0, 0.0, M_PI - 1e-9);
  EXPECT_LT((logSO3(expSO3(near_pi)) - near_pi).norm(), 1e-7);
}

TEST(So3, RightJacobianMatchesDefinition) {
  std::mt19937 rng(2);
  for (double scale : {1e-8, 0.3, 1.2}) {
    const Eigen::Vector3d theta = randomVector(rng, scale);
    const Eigen::Matrix3d jr = rightJacobianSO3(theta);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = h;
      // Exp(theta + d) = Exp(theta) Exp(Jr d)
      const Eigen::Vector3d lhs = logSO3(expSO3(theta).transpose() * expSO3(theta + d)) / h;
      EXPECT_LT((lhs - jr.col(k)).norm(), 1e-5);
    }
    EXPECT_LT((rightJacobianInverseSO3(theta) * jr - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  }
}

TEST(Se3, ExpLogRoundTrip) {
  std::mt19937 rng(4);
  for (int i = 0; i < 20; ++i) {
    Vector6d xi;
    xi << randomVector(rng, 5.0), randomVector(rng, 1.0);
    EXPECT_LT((logSE3(expSE3(xi)) - xi).norm(), 1e-9);
  }
}

TEST(Retract, LocalCoordinatesInvertsRetract) {
  std::mt19937 rng(5);
  Pose3 x = Pose3::Identity();
  x.linear() = expSO3(randomVector(rng, 1.0));
  x.translation() = randomVector(rng, 10.0);
  Vector6d d;
  d << randomVector(rng, 1.0), randomVector(rng, 0.5);
  const Pose3 y = retract(x, d);
  EXPECT_LT((localCoordinates(x, y) - d).norm(), 1e-10);
  EXPECT_LT((y.translation() - x.translation() - d.head<3>()).norm(), 1e-12);
}

TEST(YawJacobian, MatchesFiniteDifferences) {
  for (double tilt : {0.0, 0.2, -0.4}) {
    const Eigen::Matrix3d r = rotationFromRollPitchYaw(tilt, 0.5 * tilt, 1.1);
    const Eigen::RowVector3d j = yawJacobianRightPerturbation(r);
    const double h = 1e-7;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = h;
      const double numeric = wrapAngle(yawOf(r * expSO3(d)) - yawOf(r)) / h;
      EXPECT_NEAR(numeric, j[k], 1e-6);
    }
    if (tilt == 0.0) {
      EXPECT_LT((j - Eigen::RowVector3d(0, 0, 1)).norm(), 1e-12);
    }
  }
}

}  // namespace
}  // namespace pidloc
