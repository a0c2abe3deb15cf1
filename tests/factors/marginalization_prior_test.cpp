#include "pidloc/factors/marginalization_prior.h"

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <array>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/prior_factor.h"
#include "pidloc/factors/relative_pose_factor.h"
#include "test_helpers.h"

namespace pidloc {
namespace {

using Block = std::array<double, 7>;

Matrix6d odometryCovariance() {
  return (Vector6d() << 0.01, 0.01, 0.02, 1e-4, 1e-4, 2e-4).finished().asDiagonal();
}

struct ThreePoses {
  std::array<Pose3, 3> truth;
  PriorFactor prior;
  RelativePoseFactor odometry01, odometry12;
  AbsolutePoseFactor fix1;
  std::array<Block, 3> x;

  explicit ThreePoses(std::mt19937& rng)
      : truth{Pose3::Identity(), toPose3({5.0, 0.5, 0.1}), toPose3({10.0, 1.5, 0.2})},
        prior(Pose3::Identity(), Matrix6d::Identity() * 0.1),
        odometry01(truth[0].inverse() * truth[1] * testing::randomPose(rng, 0.05),
                   odometryCovariance()),
        odometry12(truth[1].inverse() * truth[2] * testing::randomPose(rng, 0.05),
                   odometryCovariance()),
        fix1({5.5, 0.0, 0.12}, Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal()) {
    for (int i = 0; i < 3; ++i) {
      poseToParameters(truth[i] * testing::randomPose(rng, 0.02), x[i].data());
    }
  }
};

void solve(ceres::Problem* problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.max_num_iterations = 100;
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable());
}

ceres::Problem::Options borrowed() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

TEST(MarginalizationPrior, EliminatingAStateKeepsTheOptimumOfTheOthers) {
  std::mt19937 rng(20);
  ThreePoses g(rng);
  PoseManifold manifold;
  ceres::HuberLoss huber(1.345);
  {
    ceres::Problem full(borrowed());
    for (auto& x : g.x) full.AddParameterBlock(x.data(), 7, &manifold);
    full.AddResidualBlock(&g.prior, nullptr, g.x[0].data());
    full.AddResidualBlock(&g.odometry01, nullptr, g.x[0].data(), g.x[1].data());
    full.AddResidualBlock(&g.odometry12, nullptr, g.x[1].data(), g.x[2].data());
    full.AddResidualBlock(&g.fix1, &huber, g.x[1].data());
    solve(&full);
  }
  const Pose3 full_1 = poseFromParameters(g.x[1].data());
  const Pose3 full_2 = poseFromParameters(g.x[2].data());

  const std::vector<MarginalizationBlock> blocks = {{g.x[0].data(), 7, &manifold},
                                                    {g.x[1].data(), 7, &manifold}};
  const std::vector<MarginalizationResidual> residuals = {
      {&g.prior, nullptr, {g.x[0].data()}},
      {&g.odometry01, nullptr, {g.x[0].data(), g.x[1].data()}}};
  auto marginal = MarginalizationPrior::create(blocks, residuals, {g.x[0].data()});
  ASSERT_NE(marginal, nullptr);
  EXPECT_EQ(marginal->rank(), 6);
  EXPECT_EQ(marginal->keptValues(), std::vector<double*>{g.x[1].data()});

  // Perturb the kept states and re-solve without x0: the optimum must come back.
  poseToParameters(full_1 * testing::randomPose(rng, 0.3), g.x[1].data());
  poseToParameters(full_2 * testing::randomPose(rng, 0.3), g.x[2].data());
  ceres::Problem reduced(borrowed());
  reduced.AddParameterBlock(g.x[1].data(), 7, &manifold);
  reduced.AddParameterBlock(g.x[2].data(), 7, &manifold);
  reduced.AddResidualBlock(marginal.get(), nullptr, g.x[1].data());
  reduced.AddResidualBlock(&g.odometry12, nullptr, g.x[1].data(), g.x[2].data());
  reduced.AddResidualBlock(&g.fix1, &huber, g.x[1].data());
  solve(&reduced);
  EXPECT_LT(localCoordinates(full_1, poseFromParameters(g.x[1].data())).norm(), 1e-6);
  EXPECT_LT(localCoordinates(full_2, poseFromParameters(g.x[2].data())).norm(), 1e-6);
}

TEST(MarginalizationPrior, HessianIsTheSchurComplement) {
  std::mt19937 rng(21);
  ThreePoses g(rng);
  PoseManifold manifold;
  const std::vector<MarginalizationBlock> blocks = {{g.x[0].data(), 7, &manifold},
                                                    {g.x[1].data(), 7, &manifold}};
  auto marginal =
      MarginalizationPrior::create(blocks,
                                   {{&g.prior, nullptr, {g.x[0].data()}},
                                    {&g.odometry01, nullptr, {g.x[0].data(), g.x[1].data()}}},
                                   {g.x[0].data()});
  // Reference: tangent Jacobians from the GTSAM-style interface.
  const Pose3 x0 = poseFromParameters(g.x[0].data()), x1 = poseFromParameters(g.x[1].data());
  Eigen::MatrixXd hp, ha, hb;
  g.prior.evaluateError(x0, &hp);
  g.odometry01.evaluateError(x0, x1, &ha, &hb);
  const Matrix6d sp = g.prior.noiseModel().gaussian().sqrtInformation();
  const Matrix6d so = g.odometry01.noiseModel().gaussian().sqrtInformation();
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(12, 12);
  j.block(0, 0, 6, 6) = sp * hp;
  j.block(6, 0, 6, 6) = so * ha;
  j.block(6, 6, 6, 6) = so * hb;
  const Eigen::MatrixXd h = j.transpose() * j;
  const Eigen::MatrixXd schur = h.block(6, 6, 6, 6) - h.block(6, 0, 6, 6) *
                                                          h.block(0, 0, 6, 6).inverse() *
                                                          h.block(0, 6, 6, 6);
  EXPECT_LT((marginal->hessian() - schur).cwiseAbs().maxCoeff(), 1e-6 * schur.norm());
}

TEST(MarginalizationPrior, JacobianMatchesNumericDerivativeAwayFromTheLinearizationPoint) {
  std::mt19937 rng(22);
  ThreePoses g(rng);
  PoseManifold manifold;
  auto marginal =
      MarginalizationPrior::create({{g.x[0].data(), 7, &manifold}, {g.x[1].data(), 7, &manifold}},
                                   {{&g.prior, nullptr, {g.x[0].data()}},
                                    {&g.odometry01, nullptr, {g.x[0].data(), g.x[1].data()}}},
                                   {g.x[0].data()});
  const Pose3 x = poseFromParameters(g.x[1].data()) * testing::randomPose(rng, 0.5);
  auto residual = [&](const Pose3& p) {
    Block v;
    poseToParameters(p, v.data());
    const double* blocks[] = {v.data()};
    Eigen::VectorXd r(marginal->num_residuals());
    marginal->Evaluate(blocks, r.data(), nullptr);
    return r;
  };
  Block v;
  poseToParameters(x, v.data());
  const double* blocks[] = {v.data()};
  Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> ambient(marginal->num_residuals(), 7);
  double* jacobians[] = {ambient.data()};
  Eigen::VectorXd r(marginal->num_residuals());
  marginal->Evaluate(blocks, r.data(), jacobians);
  const Eigen::MatrixXd tangent = ambient * posePlusJacobian(v.data());
  const Eigen::MatrixXd numeric = testing::numericJacobian(residual, x);
  EXPECT_LT((tangent - numeric).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + numeric.norm()));
}

TEST(MarginalizationPrior, DropsUnobservedDirections) {
  std::mt19937 rng(23);
  ThreePoses g(rng);
  PoseManifold manifold;
  // Only a 3-DoF fix on x0 and odometry to x1: x1 learns x, y, yaw, nothing about z, roll, pitch.
  AbsolutePoseFactor fix0({0.0, 0.0, 0.0}, Eigen::Matrix3d::Identity());
  auto marginal = MarginalizationPrior::create(
      {{g.x[0].data(), 7, &manifold}, {g.x[1].data(), 7, &manifold}},
      {{&fix0, nullptr, {g.x[0].data()}}, {&g.odometry01, nullptr, {g.x[0].data(), g.x[1].data()}}},
      {g.x[0].data()});
  ASSERT_NE(marginal, nullptr);
  EXPECT_EQ(marginal->rank(), 3);
  EXPECT_EQ(marginal->num_residuals(), 3);
  // Nothing kept.
  EXPECT_EQ(MarginalizationPrior::create({{g.x[0].data(), 7, &manifold}},
                                         {{&fix0, nullptr, {g.x[0].data()}}}, {g.x[0].data()}),
            nullptr);
  // A residual on a block that was not declared.
  EXPECT_THROW(MarginalizationPrior::create(
                   {{g.x[0].data(), 7, &manifold}},
                   {{&g.odometry01, nullptr, {g.x[0].data(), g.x[1].data()}}}, {g.x[0].data()}),
               std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
