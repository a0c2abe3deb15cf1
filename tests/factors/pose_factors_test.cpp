// Numeric-vs-analytic Jacobians and bad input for AbsolutePoseFactor, GravityFactor,
// RelativePoseFactor and PriorFactor, through both interfaces (GTSAM-style evaluateError and
// ceres::CostFunction).

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/gravity_factor.h"
#include "pidloc/factors/height_factor.h"
#include "pidloc/factors/prior_factor.h"
#include "pidloc/factors/relative_pose_factor.h"
#include "test_helpers.h"

namespace pidloc {
namespace {

using testing::numericJacobian;
using testing::randomPose;

Matrix6d randomCovariance(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Matrix6d a;
  for (int i = 0; i < 36; ++i) a(i) = n(rng);
  return a * a.transpose() + 0.1 * Matrix6d::Identity();
}

// Tangent Jacobian Ceres sees: ambient Jacobian times the manifold's PlusJacobian.
Eigen::MatrixXd ceresTangentJacobian(const ceres::CostFunction& cost,
                                     std::vector<const double*> blocks, int which) {
  const int rows = cost.num_residuals();
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> ambient(
      blocks.size(), Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>(rows, 7));
  std::vector<double*> pointers;
  for (auto& a : ambient) pointers.push_back(a.data());
  Eigen::VectorXd r(rows);
  EXPECT_TRUE(cost.Evaluate(blocks.data(), r.data(), pointers.data()));
  return ambient[which] * posePlusJacobian(blocks[which]);
}

// Whitened residual of `cost` with block `which` replaced by `pose`.
Eigen::VectorXd ceresResidual(const ceres::CostFunction& cost, std::vector<Pose3> poses) {
  std::vector<std::array<double, 7>> values(poses.size());
  std::vector<const double*> blocks;
  for (size_t i = 0; i < poses.size(); ++i) {
    poseToParameters(poses[i], values[i].data());
    blocks.push_back(values[i].data());
  }
  Eigen::VectorXd r(cost.num_residuals());
  cost.Evaluate(blocks.data(), r.data(), nullptr);
  return r;
}

// A unary factor's Jacobians against central differences, through both interfaces: GTSAM's
// evaluateError (tolerance 1e-6) and Ceres' whitened ambient Jacobian mapped back through
// PlusJacobian (`ceres_tolerance`, whitening scales the differences).
template <typename Factor>
void expectUnaryJacobiansMatch(const Factor& factor, const Pose3& x, double ceres_tolerance,
                               int trial) {
  Eigen::MatrixXd h;
  factor.evaluateError(x, &h);
  const Eigen::MatrixXd numeric =
      numericJacobian([&](const Pose3& p) { return factor.evaluateError(p); }, x);
  EXPECT_LT((h - numeric).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
  double values[7];
  poseToParameters(x, values);
  const Eigen::MatrixXd tangent = ceresTangentJacobian(factor, {values}, 0);
  const Eigen::MatrixXd ceres_numeric =
      numericJacobian([&](const Pose3& p) { return ceresResidual(factor, {p}); }, x);
  EXPECT_LT((tangent - ceres_numeric).cwiseAbs().maxCoeff(), ceres_tolerance) << "trial " << trial;
  EXPECT_TRUE(ceresResidual(factor, {x}).isApprox(factor.noiseModel().whiten(factor.error(x))));
}

TEST(AbsolutePoseFactor, ErrorIsPlanarDifferenceWithWrappedYaw) {
  const AbsolutePoseFactor factor({10.0, -5.0, M_PI - 0.01}, Eigen::Matrix3d::Identity());
  const Pose3 x = toPose3({11.0, -3.0, -M_PI + 0.02}, 7.0);
  const Eigen::Vector3d e = factor.error(x);
  EXPECT_NEAR(e.x(), 1.0, 1e-12);
  EXPECT_NEAR(e.y(), 2.0, 1e-12);
  EXPECT_NEAR(e.z(), 0.03, 1e-12);  // across +-pi, not -2 pi + 0.03
}

TEST(AbsolutePoseFactor, JacobiansMatchNumericDerivatives) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 30; ++trial) {
    const Pose3 x = randomPose(rng);
    Eigen::Matrix3d covariance = randomCovariance(rng).topLeftCorner<3, 3>();
    const AbsolutePoseFactor factor(toPose2(randomPose(rng)), covariance);
    expectUnaryJacobiansMatch(factor, x, 1e-5, trial);
  }
}

TEST(AbsolutePoseFactor, LeavesHeightRollAndPitchFree) {
  const AbsolutePoseFactor factor({1.0, 2.0, 0.3}, Eigen::Matrix3d::Identity());
  const Pose3 flat = toPose3({1.0, 2.0, 0.3});
  Pose3 tilted = flat;
  tilted.linear() = rotationFromRollPitchYaw(0.2, -0.1, 0.3);
  tilted.translation().z() = 5.0;
  EXPECT_LT(factor.error(tilted).norm(), 1e-12);
  AbsolutePoseFactor::Jacobian h;
  factor.error(flat, &h);
  EXPECT_EQ(h.col(2).norm(), 0.0);  // z
}

TEST(AbsolutePoseFactor, RejectsBadInput) {
  try {
    AbsolutePoseFactor({std::nan(""), 0.0, 0.0}, Eigen::Matrix3d::Identity());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
  }
  Eigen::Matrix3d not_pd = Eigen::Matrix3d::Identity();
  not_pd(2, 2) = -1.0;
  EXPECT_THROW(AbsolutePoseFactor({0, 0, 0}, not_pd), std::invalid_argument);
}

TEST(GravityFactor, ErrorIsTheSineOfTheTiltAndIgnoresYawAndPosition) {
  const Eigen::Matrix3d truth = rotationFromRollPitchYaw(0.05, -0.08, 1.2);
  const GravityFactor factor(3.7 * truth.transpose() * Eigen::Vector3d::UnitZ(), 0.01);
  EXPECT_NEAR(factor.measuredUp().norm(), 1.0, 1e-15);
  Pose3 x = Pose3::Identity();
  x.linear() = truth;
  EXPECT_LT(factor.error(x).norm(), 1e-12);
  // Yaw about the map's vertical and any translation leave the gravity direction alone.
  Pose3 turned = x;
  turned.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()) * truth;
  turned.translation() = Eigen::Vector3d(10.0, -4.0, 3.0);
  EXPECT_LT(factor.error(turned).norm(), 1e-12);
  // A further tilt of 0.1 rad about a body axis orthogonal to the up direction: |e| = sin(0.1).
  const Eigen::Vector3d axis = factor.measuredUp().cross(Eigen::Vector3d::UnitX()).normalized();
  Pose3 tilted = x;
  tilted.linear() = truth * Eigen::AngleAxisd(0.1, axis).toRotationMatrix();
  EXPECT_NEAR(factor.error(tilted).norm(), std::sin(0.1), 1e-12);
}

TEST(GravityFactor, JacobiansMatchNumericDerivatives) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 30; ++trial) {
    const Pose3 x = randomPose(rng);
    const Pose3 measured = randomPose(rng);
    const GravityFactor factor(measured.linear().transpose() * Eigen::Vector3d::UnitZ(), 0.02);
    expectUnaryJacobiansMatch(factor, x, 1e-3, trial);
    GravityFactor::Jacobian h;
    factor.error(x, &h);
    EXPECT_EQ(h.leftCols<3>().norm(), 0.0);  // position does not enter
  }
}

TEST(GravityFactor, CeresRecoversRollAndPitchAndKeepsYaw) {
  // A pose 6 degrees off in roll and pitch, held loosely by a prior at that wrong pose:
  // a tight gravity factor levels it and leaves its yaw and position where the prior has them.
  const Eigen::Matrix3d truth = rotationFromRollPitchYaw(0.03, 0.02, -0.7);
  Pose3 start = Pose3::Identity();
  start.linear() = rotationFromRollPitchYaw(0.03 + 0.1, 0.02 - 0.1, -0.7);
  start.translation() = Eigen::Vector3d(5.0, 6.0, 7.0);
  const PriorFactor prior(start, Matrix6d::Identity());
  const GravityFactor gravity(truth.transpose() * Eigen::Vector3d::UnitZ(), 1e-4);
  std::array<double, 7> x{};
  poseToParameters(start, x.data());
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  PoseManifold manifold;
  problem.AddParameterBlock(x.data(), 7, &manifold);
  problem.AddResidualBlock(const_cast<PriorFactor*>(&prior), nullptr, x.data());
  problem.AddResidualBlock(const_cast<GravityFactor*>(&gravity), nullptr, x.data());
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  const Pose3 solved = poseFromParameters(x.data());
  const Eigen::Vector3d rpy = rollPitchYawOf(solved.linear());
  EXPECT_NEAR(rpy.x(), 0.03, 1e-4);
  EXPECT_NEAR(rpy.y(), 0.02, 1e-4);
  EXPECT_NEAR(rpy.z(), -0.7, 0.02);  // yaw moves only through the roll/pitch coupling
  EXPECT_LT((solved.translation() - start.translation()).norm(), 1e-6);
}

TEST(GravityFactor, RejectsBadInput) {
  EXPECT_THROW(GravityFactor(Eigen::Vector3d::Zero(), 0.01), std::invalid_argument);
  EXPECT_THROW(GravityFactor(Eigen::Vector3d(0.0, std::nan(""), 1.0), 0.01), std::invalid_argument);
  EXPECT_THROW(GravityFactor(Eigen::Vector3d::UnitZ(), 0.0), std::invalid_argument);
  EXPECT_THROW(GravityFactor(Eigen::Vector3d::UnitZ(), std::nan("")), std::invalid_argument);
}

TEST(HeightFactor, ErrorIsTheHeightAboveTheTerrainPlaneLessTheBodyHeight) {
  TerrainPlane plane;
  plane.centre = Eigen::Vector2d(10.0, 20.0);
  plane.height = 5.0;
  plane.gradient = Eigen::Vector2d(0.05, -0.02);  // 5 % up to the east, 2 % down to the north
  const HeightFactor factor(plane, 0.92, 0.3);
  Pose3 x = Pose3::Identity();
  x.linear() = rotationFromRollPitchYaw(0.1, -0.05, 2.0);  // attitude does not enter
  x.translation() = Eigen::Vector3d(14.0, 19.0, 5.0 + 0.2 + 0.02 + 0.92 + 0.4);
  EXPECT_NEAR(factor.error(x)(0), 0.4, 1e-12);
}

TEST(HeightFactor, JacobiansMatchNumericDerivatives) {
  std::mt19937 rng(13);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    TerrainPlane plane;
    plane.centre = Eigen::Vector2d(n(rng), n(rng)) * 10.0;
    plane.height = n(rng);
    plane.gradient = Eigen::Vector2d(n(rng), n(rng)) * 0.1;
    const HeightFactor factor(plane, 0.9, 0.2);
    expectUnaryJacobiansMatch(factor, randomPose(rng), 1e-4, trial);
  }
}

TEST(HeightFactor, RejectsBadInput) {
  TerrainPlane plane;
  EXPECT_THROW(HeightFactor(plane, 0.9, 0.0), std::invalid_argument);
  EXPECT_THROW(HeightFactor(plane, std::nan(""), 0.3), std::invalid_argument);
  plane.gradient.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(HeightFactor(plane, 0.9, 0.3), std::invalid_argument);
}

TEST(RelativePoseFactor, ZeroErrorAtTheMeasurement) {
  std::mt19937 rng(11);
  const Pose3 a = randomPose(rng), b = randomPose(rng);
  const RelativePoseFactor factor(a.inverse() * b, Matrix6d::Identity());
  EXPECT_LT(factor.error(a, b).norm(), 1e-12);
}

TEST(RelativePoseFactor, JacobiansMatchNumericDerivatives) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 30; ++trial) {
    const Pose3 a = randomPose(rng), b = randomPose(rng);
    // Measurement near the estimate (as in practice) and far from it (Jr^-1 matters).
    const Pose3 measured = trial % 2 ? a.inverse() * b * randomPose(rng, 0.1) : randomPose(rng);
    const RelativePoseFactor factor(measured, randomCovariance(rng));
    Eigen::MatrixXd h_a, h_b;
    factor.evaluateError(a, b, &h_a, &h_b);
    const Eigen::MatrixXd n_a =
        numericJacobian([&](const Pose3& p) { return factor.evaluateError(p, b); }, a);
    const Eigen::MatrixXd n_b =
        numericJacobian([&](const Pose3& p) { return factor.evaluateError(a, p); }, b);
    EXPECT_LT((h_a - n_a).cwiseAbs().maxCoeff(), 1e-5) << "trial " << trial;
    EXPECT_LT((h_b - n_b).cwiseAbs().maxCoeff(), 1e-5) << "trial " << trial;
    double va[7], vb[7];
    poseToParameters(a, va);
    poseToParameters(b, vb);
    const Eigen::MatrixXd t_a = ceresTangentJacobian(factor, {va, vb}, 0);
    const Eigen::MatrixXd t_b = ceresTangentJacobian(factor, {va, vb}, 1);
    const Eigen::MatrixXd c_a = numericJacobian(
        [&](const Pose3& p) {
          return ceresResidual(factor, {p, b});
        },
        a);
    const Eigen::MatrixXd c_b = numericJacobian(
        [&](const Pose3& p) {
          return ceresResidual(factor, {a, p});
        },
        b);
    EXPECT_LT((t_a - c_a).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + c_a.cwiseAbs().maxCoeff()));
    EXPECT_LT((t_b - c_b).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + c_b.cwiseAbs().maxCoeff()));
  }
}

TEST(RelativePoseFactor, RejectsBadInput) {
  Pose3 nan = Pose3::Identity();
  nan.translation().y() = std::nan("");
  EXPECT_THROW(RelativePoseFactor(nan, Matrix6d::Identity()), std::invalid_argument);
  Matrix6d singular = Matrix6d::Identity();
  singular(4, 4) = 0.0;
  EXPECT_THROW(RelativePoseFactor(Pose3::Identity(), singular), std::invalid_argument);
}

TEST(PriorFactor, JacobiansMatchNumericDerivatives) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 30; ++trial) {
    const Pose3 x = randomPose(rng);
    const PriorFactor factor(randomPose(rng), randomCovariance(rng));
    Eigen::MatrixXd h;
    factor.evaluateError(x, &h);
    const Eigen::MatrixXd numeric =
        numericJacobian([&](const Pose3& p) { return factor.evaluateError(p); }, x);
    EXPECT_LT((h - numeric).cwiseAbs().maxCoeff(), 1e-5) << "trial " << trial;
    double values[7];
    poseToParameters(x, values);
    const Eigen::MatrixXd tangent = ceresTangentJacobian(factor, {values}, 0);
    const Eigen::MatrixXd ceres_numeric =
        numericJacobian([&](const Pose3& p) { return ceresResidual(factor, {p}); }, x);
    EXPECT_LT((tangent - ceres_numeric).cwiseAbs().maxCoeff(),
              1e-4 * (1.0 + ceres_numeric.cwiseAbs().maxCoeff()));
  }
}

TEST(PriorFactor, ErrorIsLocalCoordinatesAndBadInputThrows) {
  std::mt19937 rng(14);
  const Pose3 m = randomPose(rng), x = randomPose(rng);
  const PriorFactor factor(m, Matrix6d::Identity());
  EXPECT_TRUE(factor.error(x).isApprox(localCoordinates(m, x)));
  Matrix6d asymmetric = Matrix6d::Identity();
  asymmetric(0, 5) = 0.3;
  EXPECT_THROW(PriorFactor(m, asymmetric), std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
