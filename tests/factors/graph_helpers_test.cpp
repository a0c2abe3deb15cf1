// The helpers for users' own graphs: a factor's chi-square gate against a prediction, and a
// pose's marginal covariance in pidloc's tangent, checked against Ceres' own Covariance.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/add_factor.h"
#include "pidloc/factors/innovation_gate.h"
#include "pidloc/factors/marginal_covariance.h"
#include "pidloc/factors/pose_manifold.h"
#include "pidloc/factors/prior_factor.h"
#include "pidloc/factors/relative_pose_factor.h"

namespace pidloc {
namespace {

TEST(InnovationGate, AddsThePredictionsCovarianceToTheFactorsAndUsesTheChiSquareQuantile) {
  const Eigen::Matrix3d r = Eigen::Vector3d(3.0, 3.0, 0.01).asDiagonal();
  Vector6d p_diag;
  p_diag << 1.0, 2.0, 5.0, 0.1, 0.1, 0.03;
  const Matrix6d p = p_diag.asDiagonal();
  // At the identity the fix sees x, y and the rotation about z: S = diag(1 + 3, 2 + 3, 0.03 +
  // 0.01).
  const Innovation near =
      innovationOf(AbsolutePoseFactor({1.0, 0.0, 0.0}, r), Pose3::Identity(), p);
  EXPECT_EQ(near.dof, 3);
  EXPECT_NEAR(near.mahalanobis_squared, 1.0 / 4.0, 1e-12);
  EXPECT_TRUE(near.accepts(0.999));
  const Innovation far = innovationOf(AbsolutePoseFactor({0.0, 9.0, 0.2}, r), Pose3::Identity(), p);
  EXPECT_NEAR(far.mahalanobis_squared, 81.0 / 5.0 + 0.04 / 0.04, 1e-9);
  EXPECT_FALSE(far.accepts(0.999));  // 17.2 > 16.27
  EXPECT_TRUE(far.accepts(0.9999));  // 17.2 < 21.1
}

TEST(MarginalCovariance, EqualsCeresCovarianceInTheTangentOfAChain) {
  std::array<std::array<double, kPoseAmbientSize>, 3> x;
  const Pose3 step = toPose3({1.0, 0.2, 0.3});
  Pose3 pose = Pose3::Identity();
  ceres::Problem problem;
  std::vector<double*> blocks;
  Vector6d odo_sigma;
  odo_sigma << 0.1, 0.05, 0.02, 0.01, 0.01, 0.03;
  for (int k = 0; k < 3; ++k) {
    poseToParameters(pose, x[k].data());
    problem.AddParameterBlock(x[k].data(), kPoseAmbientSize, new PoseManifold);
    blocks.push_back(x[k].data());
    if (k == 0)
      addFactor(&problem, std::make_unique<PriorFactor>(pose, Matrix6d::Identity() * 0.04),
                x[0].data());
    else
      addFactor(
          &problem,
          std::make_unique<RelativePoseFactor>(step, Matrix6d(odo_sigma.cwiseAbs2().asDiagonal())),
          x[k - 1].data(), x[k].data());
    pose = pose * step;
  }
  addFactor(&problem,
            std::make_unique<AbsolutePoseFactor>(
                toPose2(pose * step.inverse()),
                Eigen::Vector3d(0.5, 0.5, 0.01).asDiagonal().toDenseMatrix()),
            x[2].data());
  const Matrix6d ours = poseMarginalCovariance(&problem, blocks, 2);

  ceres::Covariance::Options options;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> wanted{{x[2].data(), x[2].data()}};
  ASSERT_TRUE(covariance.Compute(wanted, &problem));
  Matrix6d theirs;
  covariance.GetCovarianceBlockInTangentSpace(x[2].data(), x[2].data(), theirs.data());
  EXPECT_TRUE(ours.isApprox(theirs, 1e-8)) << ours << "\n\n" << theirs;
  // The fix shrinks x-y below the prior's 0.2 m plus two steps of odometry.
  EXPECT_LT(ours(0, 0), 0.5);
  EXPECT_THROW(poseMarginalCovariance(&problem, blocks, 3), std::out_of_range);
}

}  // namespace
}  // namespace pidloc
