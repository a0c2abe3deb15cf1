// addFactor (factors/add_factor.h): a factor with a robust noise model is robust in the Ceres
// problem it is added to, with no extra step. These tests fail if the loss is dropped.
#include "pidloc/factors/add_factor.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/pose_manifold.h"

namespace pidloc {
namespace {

RobustNoise<3> fixNoise(const MEstimator& estimator) {
  return RobustNoise<3>(GaussianNoise<3>::fromCovariance(
                            Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal().toDenseMatrix()),
                        estimator);
}

// Ceres' cost of the problem is the factor's robust loss rho(|S e|), not |S e|^2 / 2.
TEST(AddFactor, TheProblemsCostIsTheNoiseModelsRobustLoss) {
  for (const MEstimator& m :
       {MEstimator::none(), MEstimator::huber(), MEstimator::cauchy(), MEstimator::tukey()}) {
    double x[kPoseAmbientSize];
    poseToParameters(toPose3({10.0, 0.0, 0.0}), x);  // 10 sigma from the fix
    ceres::Problem problem;
    problem.AddParameterBlock(x, kPoseAmbientSize, new PoseManifold);
    const RobustNoise<3> noise = fixNoise(m);
    addFactor(&problem, std::make_unique<AbsolutePoseFactor>(Pose2{0.0, 0.0, 0.0}, noise), x);
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    EXPECT_NEAR(cost, noise.loss(Eigen::Vector3d(10.0, 0.0, 0.0)), 1e-9) << int(m.kind());
  }
}

// Nine fixes near the origin and one 50 m off: the robust solve stays with the nine, the
// Gaussian one (what dropping the loss would give) moves 5 m towards the outlier.
TEST(AddFactor, AGrossOutlierDoesNotMoveARobustSolve) {
  const auto solve = [](const MEstimator& m) {
    double x[kPoseAmbientSize];
    poseToParameters(toPose3({1.0, 1.0, 0.0}), x);
    ceres::Problem problem;
    problem.AddParameterBlock(x, kPoseAmbientSize, new PoseManifold);
    for (int i = 0; i < 10; ++i) {
      const Pose2 fix = i == 9 ? Pose2{50.0, 0.0, 0.0} : Pose2{0.1 * (i % 3 - 1), 0.0, 0.0};
      addFactor(&problem, std::make_unique<AbsolutePoseFactor>(fix, fixNoise(m)), x);
    }
    ceres::Solver::Options options;
    options.max_num_iterations = 50;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return toPose2(poseFromParameters(x)).x;
  };
  EXPECT_LT(std::abs(solve(MEstimator::huber())), 0.4);
  EXPECT_LT(std::abs(solve(MEstimator::cauchy())), 0.2);
  EXPECT_NEAR(solve(MEstimator::none()), 5.0, 0.1);
}

}  // namespace
}  // namespace pidloc
