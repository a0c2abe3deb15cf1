// The helpers for users' own graphs: a factor's chi-square gate against a prediction, and a
// pose's marginal covariance in pidloc's tangent, checked against Ceres' own Covariance.
#include <ceres/ceres.h>
#include <ceres/crs_matrix.h>
#include <gtest/gtest.h>

#include <random>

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

// A chain of `n` poses with odometry and a fix on the last, and no prior: the gauge is whatever
// block the test holds constant.
class Chain {
 public:
  explicit Chain(int n) : x_(n) {
    const Pose3 step = toPose3({1.0, 0.2, 0.3});
    const Matrix6d odometry =
        (Vector6d() << 0.01, 0.0025, 4e-4, 1e-4, 1e-4, 9e-4).finished().asDiagonal();
    Pose3 pose = Pose3::Identity();
    for (int k = 0; k < n; ++k) {
      poseToParameters(pose, x_[k].data());
      problem_.AddParameterBlock(x_[k].data(), kPoseAmbientSize, new PoseManifold);
      blocks_.push_back(x_[k].data());
      if (k > 0)
        addFactor(&problem_, std::make_unique<RelativePoseFactor>(step, odometry), x_[k - 1].data(),
                  x_[k].data());
      pose = pose * step;
    }
    addFactor(&problem_,
              std::make_unique<AbsolutePoseFactor>(
                  toPose2(pose * step.inverse()),
                  Eigen::Vector3d(0.5, 0.5, 0.01).asDiagonal().toDenseMatrix()),
              x_[n - 1].data());
  }
  ceres::Problem* problem() { return &problem_; }
  const std::vector<double*>& blocks() const { return blocks_; }

  // Ceres' own covariance of block k, zero for a constant block.
  Matrix6d ceresCovariance(int k) {
    ceres::Covariance covariance{ceres::Covariance::Options()};
    const std::vector<std::pair<const double*, const double*>> wanted{{blocks_[k], blocks_[k]}};
    EXPECT_TRUE(covariance.Compute(wanted, &problem_));
    Matrix6d out;
    covariance.GetCovarianceBlockInTangentSpace(blocks_[k], blocks_[k], out.data());
    return out;
  }
  // A second reference for a constant block in the list: J of every listed block, the constant
  // one's columns zero, and a pseudo-inverse of the dense J^T J.
  Matrix6d pseudoInverseCovariance(std::size_t index) {
    ceres::Problem::EvaluateOptions options;
    options.parameter_blocks = blocks_;
    ceres::CRSMatrix crs;
    problem_.Evaluate(options, nullptr, nullptr, nullptr, &crs);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int row = 0; row < crs.num_rows; ++row)
      for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) j(row, crs.cols[k]) = crs.values[k];
    const Eigen::MatrixXd h = j.transpose() * j;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(h.rows(), kPoseTangentSize);
    rhs.middleRows(index * kPoseTangentSize, kPoseTangentSize).setIdentity();
    const Eigen::MatrixXd solution = h.completeOrthogonalDecomposition().solve(rhs);
    return solution.middleRows(index * kPoseTangentSize, kPoseTangentSize);
  }

 private:
  std::vector<std::array<double, kPoseAmbientSize>> x_;
  ceres::Problem problem_;
  std::vector<double*> blocks_;
};

// A constant block in the list (the first pose, or one in the middle) is known: zero marginal,
// and the others are its conditionals, as Ceres' Covariance has them and as the pseudo-inverse
// of the dense Hessian gives them.
TEST(MarginalCovariance, AConstantBlockHasZeroCovarianceAndTheOthersAreConditionedOnIt) {
  for (const int constant : {0, 2}) {
    Chain chain(5);
    chain.problem()->SetParameterBlockConstant(chain.blocks()[constant]);
    for (int k = 0; k < 5; ++k) {
      const Matrix6d ours = poseMarginalCovariance(chain.problem(), chain.blocks(), k);
      if (k == constant) {
        EXPECT_TRUE(ours.isZero(0.0)) << ours;
        continue;
      }
      const Matrix6d theirs = chain.ceresCovariance(k);
      EXPECT_GT(theirs.trace(), 1e-3) << constant << " " << k;  // not trivially zero
      EXPECT_TRUE(ours.isApprox(theirs, 1e-8)) << constant << " " << k << "\n"
                                               << ours << "\n\n"
                                               << theirs;
      EXPECT_TRUE(ours.isApprox(chain.pseudoInverseCovariance(k), 1e-8)) << constant << " " << k;
      // Leaving the constant block out of the list is the same question.
      std::vector<double*> without = chain.blocks();
      without.erase(without.begin() + constant);
      EXPECT_TRUE(ours.isApprox(
          poseMarginalCovariance(chain.problem(), without, k < constant ? k : k - 1), 1e-12));
    }
  }
}

TEST(MarginalCovariance, RefusesABlockThatIsNoPoseOfTheProblem) {
  Chain chain(3);
  chain.problem()->SetParameterBlockConstant(chain.blocks()[0]);
  double stranger[kPoseAmbientSize];
  poseToParameters(Pose3::Identity(), stranger);
  std::vector<double*> blocks = chain.blocks();
  blocks.push_back(stranger);
  EXPECT_THROW(poseMarginalCovariance(chain.problem(), blocks, 1), std::invalid_argument);
  double point[3] = {0.0, 0.0, 0.0};
  chain.problem()->AddParameterBlock(point, 3);
  blocks.back() = point;
  EXPECT_THROW(poseMarginalCovariance(chain.problem(), blocks, 1), std::invalid_argument);
}

// The gate is as honest as the prediction's covariance P. 320 good fixes, each drawn from its
// own covariance around the truth, against predictions whose errors are drawn from P: gated with
// P about 1 in 1000 fails; with P ten times too small (an odometry covariance too small) most
// fail; with that P inflated by the predictions' measured NEES per degree of freedom, the gate
// is honest again.
TEST(InnovationGate, AnOverconfidentPredictionRejectsGoodFixesUntilInflatedToItsNees) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d p_sigma(3.0, 3.0, 0.05), r_sigma(0.5, 0.5, 0.01);  // x, y, yaw
  const auto planar = [](const Eigen::Vector3d& sigma, double scale) {
    Vector6d variances;
    variances << sigma(0) * sigma(0), sigma(1) * sigma(1), 1.0, 1e-4, 1e-4, sigma(2) * sigma(2);
    return Matrix6d(scale * variances.asDiagonal());
  };
  const Eigen::Matrix3d r = r_sigma.cwiseAbs2().asDiagonal();
  const Pose2 truth{120.0, -40.0, 0.7};
  std::vector<Pose3> predicted;
  std::vector<Pose2> fixes;
  const double too_small = 0.1;
  double nees = 0.0;
  for (int i = 0; i < 320; ++i) {
    const Eigen::Vector3d d(p_sigma(0) * n(rng), p_sigma(1) * n(rng), p_sigma(2) * n(rng));
    predicted.push_back(toPose3({truth.x + d(0), truth.y + d(1), truth.yaw + d(2)}));
    fixes.push_back(Pose2{truth.x + r_sigma(0) * n(rng), truth.y + r_sigma(1) * n(rng),
                          truth.yaw + r_sigma(2) * n(rng)});
    nees += d.cwiseQuotient(too_small * p_sigma.cwiseAbs2()).dot(d) / 3.0;
  }
  nees /= 320.0;
  const auto rejected = [&](const Matrix6d& p) {
    int count = 0;
    for (int i = 0; i < 320; ++i)
      count += !innovationOf(AbsolutePoseFactor(fixes[i], r), predicted[i], p).accepts(0.999);
    return count;
  };
  EXPECT_LE(rejected(planar(p_sigma, 1.0)), 3);
  EXPECT_GT(rejected(planar(p_sigma, too_small)), 160);
  EXPECT_NEAR(nees, 1.0 / too_small, 1.5);
  EXPECT_LE(rejected(planar(p_sigma, too_small * nees)), 3);
}

}  // namespace
}  // namespace pidloc
