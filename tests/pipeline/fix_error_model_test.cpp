// The fix error model (pipeline/fix_error_model.h): fixes that echo their prediction with slope
// s become unbiased, independent-looking measurements of the truth once their innovation is
// scaled by 1 / (1 - s); the identity model leaves a fix as it is; yaw wraps.
#include "pidloc/pipeline/fix_error_model.h"

#include <gtest/gtest.h>

#include <random>

namespace pidloc {
namespace {

TEST(FixErrorModel, TheIdentityModelLeavesTheFixAsTheNetworkGaveIt) {
  const FixErrorModel identity;
  Eigen::Matrix3d cov;
  cov << 4, 1, 0.1, 1, 9, 0.2, 0.1, 0.2, 0.01;
  const AbsoluteMeasurement f = identity.factorFor({3.0, -2.0, 0.5}, cov, {1.0, 1.0, 0.4});
  EXPECT_DOUBLE_EQ(f.pose.x, 3.0);
  EXPECT_DOUBLE_EQ(f.pose.y, -2.0);
  EXPECT_DOUBLE_EQ(f.pose.yaw, 0.5);
  EXPECT_TRUE(f.covariance.isApprox(cov, 1e-15));
}

// Fixes drawn as m - x = s (p - x) + n: their own errors follow the prediction's (slope s), the
// factor's errors do not (slope 0), and the factor's covariance whitens them to unit variance.
TEST(FixErrorModel, AnEchoingFixBecomesAnUnbiasedMeasurementWithItsTrueSpread) {
  const double s = 0.6, s_yaw = 0.4, sigma = 0.5, sigma_yaw = 0.02;
  FixErrorModel model;
  model.echo_slope_xy = s;
  model.echo_slope_yaw = s_yaw;
  const Eigen::Matrix3d cov = Eigen::Vector3d(sigma * sigma, sigma * sigma, sigma_yaw * sigma_yaw)
                                  .asDiagonal();  // the residual n's
  std::mt19937_64 rng(7);
  std::normal_distribution<double> start(0.0, 3.0), noise(0.0, 1.0);
  double fix_slope_num = 0, factor_slope_num = 0, den = 0, whitened = 0, yaw_slope_num = 0,
         yaw_den = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Pose2 truth{100.0 + i * 0.01, -50.0, M_PI - 0.05};  // near the wrap of yaw
    const Pose2 p{truth.x + start(rng), truth.y + start(rng),
                  wrapAngle(truth.yaw + 0.1 * start(rng))};
    const Pose2 m{
        truth.x + s * (p.x - truth.x) + sigma * noise(rng),
        truth.y + s * (p.y - truth.y) + sigma * noise(rng),
        wrapAngle(truth.yaw + s_yaw * wrapAngle(p.yaw - truth.yaw) + sigma_yaw * noise(rng))};
    const AbsoluteMeasurement f = model.factorFor(m, cov, p);
    const Eigen::Vector3d e(f.pose.x - truth.x, f.pose.y - truth.y,
                            wrapAngle(f.pose.yaw - truth.yaw));
    const Eigen::Vector2d ep(p.x - truth.x, p.y - truth.y);
    fix_slope_num += (m.translation() - truth.translation()).dot(ep);
    factor_slope_num += e.head<2>().dot(ep);
    den += ep.squaredNorm();
    yaw_slope_num += e.z() * wrapAngle(p.yaw - truth.yaw);
    yaw_den += std::pow(wrapAngle(p.yaw - truth.yaw), 2);
    whitened += e.dot(f.covariance.ldlt().solve(e));
  }
  EXPECT_NEAR(fix_slope_num / den, s, 0.01);       // the network's fix echoes
  EXPECT_NEAR(factor_slope_num / den, 0.0, 0.01);  // the factor does not
  EXPECT_NEAR(yaw_slope_num / yaw_den, 0.0, 0.01);
  EXPECT_NEAR(whitened / n, 3.0, 0.1);  // chi-square with 3 degrees of freedom
}

TEST(FixErrorModel, InflationScalesTheCovarianceAndNotTheMean) {
  FixErrorModel model;
  model.covariance_inflation = 4.0;
  const AbsoluteMeasurement f =
      model.factorFor({3.0, -2.0, 0.5}, Eigen::Matrix3d::Identity(), {1.0, 1.0, 0.4});
  EXPECT_DOUBLE_EQ(f.pose.x, 3.0);
  EXPECT_TRUE(f.covariance.isApprox(4.0 * Eigen::Matrix3d::Identity()));
}

}  // namespace
}  // namespace pidloc
