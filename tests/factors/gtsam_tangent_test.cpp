// The GTSAM adapter's tangent conversion (gtsam/tangent.h), without GTSAM: GTSAM's Pose3
// retraction x * Exp([w; v]) is rebuilt from geometry/lie.h, and the converted Jacobian of a
// factor must match a numeric derivative taken that way; covariances must map back exactly.
#include <gtest/gtest.h>

#include <random>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/gravity_factor.h"
#include "pidloc/gtsam/tangent.h"

namespace pidloc {
namespace {

// GTSAM's Pose3::retract with Expmap: x * Exp([w; v]), SE(3)'s exponential with the rotation
// first (lie.h's expSE3 takes (rho, phi), translation first).
Pose3 gtsamRetract(const Pose3& x, const Vector6d& w_v) {
  Vector6d rho_phi;
  rho_phi << w_v.tail<3>(), w_v.head<3>();
  return x * expSE3(rho_phi);
}

Pose3 randomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi[i] = n(rng) * (i < 3 ? 20.0 : 0.4);
  return expSE3(xi);
}

// The largest difference between a unary factor's Jacobian carried into GTSAM's tangent and the
// numeric derivative of its error along GTSAM's retraction, and the carried Jacobian itself.
template <typename Factor>
double gtsamJacobianError(const Factor& factor, const Pose3& x,
                          typename Factor::Jacobian* carried) {
  typename Factor::Jacobian h, numeric;
  factor.error(x, &h);
  const double step = 1e-6;
  for (int k = 0; k < 6; ++k) {
    const Vector6d d = Vector6d::Unit(k) * step;
    numeric.col(k) =
        (factor.error(gtsamRetract(x, d)) - factor.error(gtsamRetract(x, -d))) / (2 * step);
  }
  *carried = gtsamJacobian<Factor::Jacobian::RowsAtCompileTime>(h, x);
  return (*carried - numeric).cwiseAbs().maxCoeff();
}

TEST(GtsamTangent, AbsolutePoseFactorJacobianMatchesGtsamsNumericDerivative) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 x = randomPose(rng);
    const Pose2 fix = toPose2(x);
    const AbsolutePoseFactor factor({fix.x + 1.0, fix.y - 2.0, fix.yaw + 0.1},
                                    Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal());
    AbsolutePoseFactor::Jacobian carried, h;
    EXPECT_LT(gtsamJacobianError(factor, x, &carried), 1e-6) << "trial " << trial;
    // Not the same as pidloc's own: the conversion is doing something.
    factor.error(x, &h);
    EXPECT_GT((carried - h).norm(), 1e-3);
  }
}

TEST(GtsamTangent, GravityFactorJacobianMatchesToo) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const GravityFactor factor(Eigen::Vector3d(0.1, -0.05, 1.0).normalized(), 0.01);
    GravityFactor::Jacobian carried;
    EXPECT_LT(gtsamJacobianError(factor, randomPose(rng), &carried), 1e-6) << "trial " << trial;
  }
}

TEST(GtsamTangent, CovarianceMapsBackExactly) {
  std::mt19937 rng(13);
  const Pose3 x = randomPose(rng);
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
  const Matrix6d sigma_pidloc = a * a.transpose() + Matrix6d::Identity();
  const Matrix6d sigma_gtsam = gtsamCovariance(sigma_pidloc, x);
  // d_pidloc = J d_gtsam, so J Sigma_gtsam J^T must give Sigma_pidloc back.
  const Matrix6d J = pidlocFromGtsamTangent(x);
  EXPECT_LT((J * sigma_gtsam * J.transpose() - sigma_pidloc).cwiseAbs().maxCoeff(), 1e-9);
  // GTSAM's rotation block is pidloc's: the rotation is body-frame in both.
  EXPECT_LT((sigma_gtsam.topLeftCorner<3, 3>() - sigma_pidloc.bottomRightCorner<3, 3>())
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
}

}  // namespace
}  // namespace pidloc
