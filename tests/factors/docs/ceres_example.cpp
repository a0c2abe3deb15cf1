// The Ceres examples of docs/factors.md and factors/add_factor.h, compiled as they are printed
// there (docs_test.cpp checks each printed copy against its marked region below), and run.

// [doc:docs/factors.md:ceres]
#include <ceres/ceres.h>
#include <pidloc/factors/absolute_pose_factor.h>
#include <pidloc/factors/add_factor.h>
#include <pidloc/factors/innovation_gate.h>
#include <pidloc/factors/marginal_covariance.h>
#include <pidloc/factors/pose_manifold.h>
#include <pidloc/factors/relative_pose_factor.h>

using namespace pidloc;

// x0 held at the origin, x1 = x0 * odometry (RelativePoseFactor's T_0^-1 T_1 and covariance),
// and a PIDLoc fix (map-frame x, y, yaw) on x1 if the gate passes it. Returns x1.
Pose3 fuseOdometryAndFix(const Pose3& odometry, const Matrix6d& odometry_covariance,
                         const Pose2& fix, const Eigen::Matrix3d& fix_covariance) {
  double x0[kPoseAmbientSize], x1[kPoseAmbientSize];  // [px py pz qx qy qz qw]
  poseToParameters(Pose3::Identity(), x0);
  poseToParameters(odometry, x1);
  ceres::Problem problem;
  for (double* x : {x0, x1}) problem.AddParameterBlock(x, kPoseAmbientSize, new PoseManifold);
  problem.SetParameterBlockConstant(x0);
  addFactor(&problem, std::make_unique<RelativePoseFactor>(odometry, odometry_covariance), x0, x1);

  // Gate the fix against the prediction (x0, being constant, has a zero marginal), then add it
  // with a Huber loss.
  const AbsolutePoseFactor probe(fix, fix_covariance);
  const Matrix6d predicted = poseMarginalCovariance(&problem, {x0, x1}, 1);
  if (innovationOf(probe, poseFromParameters(x1), predicted).accepts(0.999)) {
    RobustNoise<3> noise(GaussianNoise3::fromCovariance(fix_covariance), MEstimator::huber());
    addFactor(&problem, std::make_unique<AbsolutePoseFactor>(fix, noise), x1);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(ceres::Solver::Options(), &problem, &summary);
  return poseFromParameters(x1);
}
// [/doc:docs/factors.md:ceres]

// Ceres' cost of the problem that add_factor.h's example builds on `x`.
double costOfARobustFix(double* x, const Pose2& fix, const Eigen::Matrix3d& fix_covariance) {
  // [doc:factors/add_factor.h]
  ceres::Problem problem;
  problem.AddParameterBlock(x, kPoseAmbientSize, new PoseManifold);
  RobustNoise<3> noise(GaussianNoise3::fromCovariance(fix_covariance), MEstimator::huber());
  addFactor(&problem, std::make_unique<AbsolutePoseFactor>(fix, noise), x);
  // [/doc:factors/add_factor.h]
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return cost;
}

#include <gtest/gtest.h>

namespace {

const Matrix6d kOdometryCovariance =
    (Vector6d() << 0.04, 0.04, 0.01, 1e-4, 1e-4, 1e-4).finished().asDiagonal();         // 0.2 m
const Eigen::Matrix3d kFixCovariance = Eigen::Vector3d(0.01, 0.01, 1e-4).asDiagonal();  // 0.1 m

// The fix 0.3 m to the side of the odometry is inside the gate (1.3 sigma of the innovation)
// and pulls x1 to the weighted mean: 0.3 * 0.04 / (0.04 + 0.01) = 0.24 m (the Huber loss is
// quadratic at the 0.6 sigma the solution leaves the fix at).
TEST(DocsExamples, TheCeresExampleFusesAFixTheGatePasses) {
  const Pose3 odometry = toPose3({10.0, 0.0, 0.0});
  const Pose3 x1 =
      fuseOdometryAndFix(odometry, kOdometryCovariance, {10.0, 0.3, 0.0}, kFixCovariance);
  EXPECT_NEAR(x1.translation().y(), 0.24, 1e-4);
  EXPECT_NEAR(x1.translation().x(), 10.0, 1e-4);
}

// 3 m off is 13 sigma of the innovation: the gate keeps the fix out and x1 stays at the odometry.
TEST(DocsExamples, TheCeresExampleGatesAGrossFixOut) {
  const Pose3 odometry = toPose3({10.0, 0.0, 0.0});
  const Pose3 x1 =
      fuseOdometryAndFix(odometry, kOdometryCovariance, {10.0, 3.0, 0.0}, kFixCovariance);
  EXPECT_TRUE(x1.isApprox(odometry, 1e-9));
}

TEST(DocsExamples, TheAddFactorExampleIsRobust) {
  double x[kPoseAmbientSize];
  poseToParameters(toPose3({1.0, 0.0, 0.0}), x);  // 10 sigma from the fix
  const RobustNoise<3> huber(GaussianNoise3::fromCovariance(kFixCovariance), MEstimator::huber());
  const double cost = costOfARobustFix(x, {0.0, 0.0, 0.0}, kFixCovariance);
  EXPECT_NEAR(cost, huber.loss(Eigen::Vector3d(1.0, 0.0, 0.0)), 1e-9);
  EXPECT_LT(cost, 0.5 * 100.0);  // the Gaussian cost, |S e|^2 / 2
}

}  // namespace
