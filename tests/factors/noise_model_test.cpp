#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "pidloc/factors/gaussian_noise.h"
#include "pidloc/factors/robust_noise.h"

namespace pidloc {
namespace {

TEST(GaussianNoise, WhiteningGivesTheMahalanobisDistance) {
  Eigen::Matrix3d covariance;
  covariance << 2.0, 0.3, 0.1, 0.3, 1.0, -0.2, 0.1, -0.2, 0.5;
  const auto noise = GaussianNoise3::fromCovariance(covariance);
  const Eigen::Vector3d e(0.4, -1.0, 0.7);
  EXPECT_NEAR(noise.mahalanobisSquared(e), e.dot(covariance.inverse() * e), 1e-12);
  EXPECT_TRUE((noise.sqrtInformation().transpose() * noise.sqrtInformation())
                  .isApprox(covariance.inverse(), 1e-12));
  const auto same = GaussianNoise3::fromSqrtInformation(noise.sqrtInformation());
  EXPECT_TRUE(same.covariance().isApprox(covariance, 1e-12));
  const auto diagonal = GaussianNoise3::fromSigmas(Eigen::Vector3d(1.5, 1.5, 0.1));
  EXPECT_NEAR(diagonal.whiten(Eigen::Vector3d(3.0, 0, 0)).x(), 2.0, 1e-12);
}

TEST(GaussianNoise, RejectsCovariancesThatAreNotSymmetricPositiveDefinite) {
  Eigen::Matrix3d indefinite = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  try {
    GaussianNoise3::fromCovariance(indefinite);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
  Eigen::Matrix3d asymmetric = Eigen::Matrix3d::Identity();
  asymmetric(0, 1) = 0.5;
  EXPECT_THROW(GaussianNoise3::fromCovariance(asymmetric), std::invalid_argument);
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(2, 2) = std::nan("");
  EXPECT_THROW(GaussianNoise3::fromCovariance(nan), std::invalid_argument);
  EXPECT_THROW(GaussianNoise3::fromCovariance(Eigen::Matrix3d::Zero()), std::invalid_argument);
  EXPECT_THROW(GaussianNoise3::fromSqrtInformation(Eigen::Matrix3d::Zero()), std::invalid_argument);
}

TEST(MEstimator, LossesMatchGtsamAndCeres) {
  for (const MEstimator& m : {MEstimator::huber(), MEstimator::cauchy(), MEstimator::tukey()}) {
    auto loss = m.makeCeresLoss();
    ASSERT_NE(loss, nullptr);
    for (double r : {0.0, 0.05, 0.5, 1.0, 2.0, 5.0, 30.0}) {
      double rho[3];
      loss->Evaluate(r * r, rho);
      EXPECT_NEAR(0.5 * rho[0], m.loss(r), 1e-12) << "r = " << r;
      // IRLS weight w = rho'(r) / r = d(0.5 rho_c)/ds * 2 = rho_c'(s).
      EXPECT_NEAR(rho[1], m.weight(r), 1e-12) << "r = " << r;
    }
  }
  EXPECT_EQ(MEstimator::none().makeCeresLoss(), nullptr);
  EXPECT_DOUBLE_EQ(MEstimator::huber().threshold(), 1.345);
  EXPECT_DOUBLE_EQ(MEstimator::cauchy().threshold(), 2.3849);
  EXPECT_DOUBLE_EQ(MEstimator::tukey().threshold(), 4.6851);
  EXPECT_THROW(MEstimator::huber(-1.0), std::invalid_argument);
}

TEST(RobustNoise, DownWeightsLargeErrors) {
  const RobustNoise<3> noise(GaussianNoise3::fromSigmas(Eigen::Vector3d::Ones()),
                             MEstimator::huber());
  EXPECT_TRUE(noise.isRobust());
  EXPECT_DOUBLE_EQ(noise.weight(Eigen::Vector3d(0.1, 0, 0)), 1.0);
  EXPECT_NEAR(noise.weight(Eigen::Vector3d(20.0, 0, 0)), 1.345 / 20.0, 1e-12);
  const RobustNoise<3> gaussian = GaussianNoise3::fromSigmas(Eigen::Vector3d::Ones());
  EXPECT_FALSE(gaussian.isRobust());
  EXPECT_NEAR(gaussian.loss(Eigen::Vector3d(2.0, 0, 0)), 2.0, 1e-12);
}

}  // namespace
}  // namespace pidloc
