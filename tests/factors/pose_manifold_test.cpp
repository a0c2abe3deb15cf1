#include "pidloc/factors/pose_manifold.h"

#include <gtest/gtest.h>

#include "test_helpers.h"

namespace pidloc {
namespace {

using RowMajor76 = Eigen::Matrix<double, 7, 6, Eigen::RowMajor>;
using RowMajor67 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

TEST(PoseManifold, PlusAndMinusMatchLieRetractAndLocalCoordinates) {
  std::mt19937 rng(1);
  PoseManifold manifold;
  for (int trial = 0; trial < 50; ++trial) {
    const Pose3 x = testing::randomPose(rng);
    const Pose3 y = testing::randomPose(rng);
    Vector6d delta = 0.5 * localCoordinates(x, testing::randomPose(rng, 1.0));
    double xp[7], yp[7], plus[7];
    poseToParameters(x, xp);
    poseToParameters(y, yp);
    manifold.Plus(xp, delta.data(), plus);
    EXPECT_TRUE(poseFromParameters(plus).isApprox(retract(x, delta), 1e-12));
    Vector6d minus;
    manifold.Minus(yp, xp, minus.data());
    EXPECT_TRUE(minus.isApprox(localCoordinates(x, y), 1e-9));
    // Minus inverts Plus.
    Vector6d back;
    manifold.Minus(plus, xp, back.data());
    EXPECT_TRUE(back.isApprox(delta, 1e-9));
  }
}

TEST(PoseManifold, PlusJacobianMatchesNumericDerivative) {
  std::mt19937 rng(2);
  PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    double x[7];
    poseToParameters(testing::randomPose(rng), x);
    RowMajor76 analytic;
    manifold.PlusJacobian(x, analytic.data());
    RowMajor76 numeric;
    const double h = 1e-7;
    for (int i = 0; i < 6; ++i) {
      double dp[6] = {0, 0, 0, 0, 0, 0}, dm[6] = {0, 0, 0, 0, 0, 0};
      dp[i] = h;
      dm[i] = -h;
      double xp[7], xm[7];
      manifold.Plus(x, dp, xp);
      manifold.Plus(x, dm, xm);
      for (int r = 0; r < 7; ++r) numeric(r, i) = (xp[r] - xm[r]) / (2 * h);
    }
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(PoseManifold, MinusJacobianMatchesNumericDerivativeAndInvertsPlusJacobian) {
  std::mt19937 rng(3);
  PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    double x[7];
    poseToParameters(testing::randomPose(rng), x);
    RowMajor67 analytic;
    manifold.MinusJacobian(x, analytic.data());
    RowMajor67 numeric;
    const double h = 1e-7;
    for (int i = 0; i < 7; ++i) {
      double yp[7], ym[7];
      std::copy(x, x + 7, yp);
      std::copy(x, x + 7, ym);
      yp[i] += h;
      ym[i] -= h;
      Vector6d mp, mm;
      manifold.Minus(yp, x, mp.data());
      manifold.Minus(ym, x, mm.data());
      numeric.col(i) = (mp - mm) / (2 * h);
    }
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-6);
    RowMajor76 plus;
    manifold.PlusJacobian(x, plus.data());
    EXPECT_TRUE((analytic * plus).isApprox(Matrix6d::Identity(), 1e-12));
  }
}

TEST(PoseManifold, PlusKeepsTheQuaternionUnitAndTakesTheShortWay) {
  PoseManifold manifold;
  double x[7];
  poseToParameters(Pose3::Identity(), x);
  const Vector6d delta = (Vector6d() << 1, 2, 3, 0, 0, 3.0).finished();
  double y[7];
  manifold.Plus(x, delta.data(), y);
  EXPECT_NEAR(Eigen::Map<Eigen::Vector4d>(y + 3).norm(), 1.0, 1e-15);
  Vector6d back;
  manifold.Minus(y, x, back.data());
  EXPECT_TRUE(back.isApprox(delta, 1e-12));
}

TEST(PoseManifold, RejectsInvalidPoses) {
  Pose3 bad = Pose3::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW(validatePose(bad, "test pose"), std::invalid_argument);
  Pose3 scaled = Pose3::Identity();
  scaled.linear() *= 2.0;
  EXPECT_THROW(validatePose(scaled, "test pose"), std::invalid_argument);
  EXPECT_NO_THROW(validatePose(Pose3::Identity(), "test pose"));
}

}  // namespace
}  // namespace pidloc
