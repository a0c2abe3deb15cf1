// OdometryCheck on a synthetic drive with known accelerations: the true motion passes, a burst
// of over-tracking is replaced by the accelerometers' motion, the velocity is carried through
// frames the odometry failed, and a wrong start is not locked out for long.
#include "pidloc/pipeline/odometry_check.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "tests/pipeline/synthetic_drive.h"

namespace pidloc {
namespace {

constexpr double kSigmaStep = 0.02;  // m, the odometry's claimed 1 sigma per frame and axis

Matrix6d odometryCovariance() {
  Vector6d sigma;
  sigma << Eigen::Vector3d::Constant(kSigmaStep), Eigen::Vector3d::Constant(1e-3);
  return sigma.cwiseAbs2().asDiagonal();
}

Pose3 trueMotion(const Drive& d, std::size_t k) {
  return d.poses[k - 1].inverse() * d.poses[k];
}

// The true velocity at frame k in its vehicle axes (central difference).
Eigen::Vector3d trueVelocity(const Drive& d, std::size_t k) {
  return d.poses[k].linear().transpose() *
         (d.poses[k + 1].translation() - d.poses[k - 1].translation()) / (2.0 * kDt);
}

Eigen::Vector3d up(const Drive& d, std::size_t k) {
  return d.poses[k].linear().transpose() * Eigen::Vector3d::UnitZ();
}

// Frame k of the drive through the check, with `motion` as the odometry's.
OdometryCheckResult checkFrame(OdometryCheck* check, const Drive& d, std::size_t k,
                               const Pose3& motion, bool measured = true) {
  return check->check(motion, odometryCovariance(), kDt, d.specific_force[k - 1],
                      d.specific_force[k], up(d, k - 1), measured);
}

TEST(OdometryCheck, PassesTheTrueMotionOfAnAcceleratingTurningCar) {
  const Drive d = hillyDrive(200);
  OdometryCheck check;
  check.setInitialVelocity(trueVelocity(d, 1) - (trueVelocity(d, 2) - trueVelocity(d, 1)));
  for (std::size_t k = 1; k + 1 < d.poses.size(); ++k) {
    const OdometryCheckResult r = checkFrame(&check, d, k, trueMotion(d, k));
    ASSERT_TRUE(r.checked);
    EXPECT_TRUE(r.consistent) << "frame " << k << ": NIS " << r.nis;
    EXPECT_TRUE(r.motion.isApprox(trueMotion(d, k)));  // a consistent frame keeps its motion
  }
  EXPECT_LT((check.velocity() - trueVelocity(d, d.poses.size() - 2)).norm(), 0.1);
}

TEST(OdometryCheck, ReplacesABurstOfOverTrackingWithTheAccelerometersMotion) {
  const Drive d = hillyDrive(160);
  OdometryCheck check;
  check.setInitialVelocity(trueVelocity(d, 1) - (trueVelocity(d, 2) - trueVelocity(d, 1)));
  int rejected = 0;
  for (std::size_t k = 1; k + 1 < d.poses.size(); ++k) {
    Pose3 motion = trueMotion(d, k);
    const bool burst = k >= 100 && k < 107;  // KITTI 02's: 7 frames, 0.3 m each too far
    if (burst) motion.translation().x() += 0.3;
    const OdometryCheckResult r = checkFrame(&check, d, k, motion);
    EXPECT_EQ(r.consistent, !burst) << "frame " << k << ": NIS " << r.nis;
    if (!burst) continue;
    ++rejected;
    EXPECT_GT((motion.translation() - trueMotion(d, k).translation()).norm(), 0.29);
    EXPECT_LT((r.motion.translation() - trueMotion(d, k).translation()).norm(), 0.05)
        << "frame " << k;
    EXPECT_TRUE(r.motion.linear().isApprox(motion.linear()));  // the rotation stays
    // Its covariance says how well the accelerometers know the step: more than nothing, and
    // without the odometry's cross terms.
    EXPECT_GT(r.covariance(0, 0), 0.0);
    EXPECT_EQ((r.covariance.topRightCorner<3, 3>().norm()), 0.0);
  }
  EXPECT_EQ(rejected, 7);
}

TEST(OdometryCheck, CarriesTheVelocityThroughFramesTheOdometryFailed) {
  const Drive d = hillyDrive(80);
  OdometryCheck check;
  check.setInitialVelocity(trueVelocity(d, 1) - (trueVelocity(d, 2) - trueVelocity(d, 1)));
  for (std::size_t k = 1; k < 40; ++k) checkFrame(&check, d, k, trueMotion(d, k));
  // One second without odometry: the accelerometers alone (the car speeds up by 1.2 m/s^2 and
  // turns meanwhile).
  for (std::size_t k = 40; k < 50; ++k) {
    Pose3 predicted = trueMotion(d, k);  // a failed frame: the rotation, no measured translation
    predicted.translation().setZero();
    const OdometryCheckResult r = checkFrame(&check, d, k, predicted, false);
    EXPECT_FALSE(r.checked);
    EXPECT_TRUE(r.consistent);
    EXPECT_TRUE(r.motion.isApprox(predicted));  // not measured: left as it is
  }
  EXPECT_LT((check.velocity() - trueVelocity(d, 49)).norm(), 0.1);
  EXPECT_GT((trueVelocity(d, 49) - trueVelocity(d, 39)).norm(), 1.0);  // it did change
}

TEST(OdometryCheck, AWrongStartVelocityIsNotTrustedForLong) {
  const Drive d = hillyDrive(100);
  OdometryCheck check;  // start sigma 0.1 m/s, but 3 m/s off
  check.setInitialVelocity(trueVelocity(d, 1) + Eigen::Vector3d(3.0, 0.0, 0.0));
  std::size_t last_rejected = 0, restarts = 0;
  for (std::size_t k = 1; k + 1 < d.poses.size(); ++k) {
    const OdometryCheckResult r = checkFrame(&check, d, k, trueMotion(d, k));
    if (!r.consistent) last_rejected = k;
    restarts += r.restarted;
  }
  EXPECT_EQ(last_rejected, 9u);  // frames 1-9, then the filter restarts from the odometry
  EXPECT_EQ(restarts, 1u);
  EXPECT_LT((check.velocity() - trueVelocity(d, d.poses.size() - 2)).norm(), 0.1);

  OdometryCheck unknown;  // no start velocity: the first frame sets it
  EXPECT_TRUE(checkFrame(&unknown, d, 1, trueMotion(d, 1)).consistent);
}

TEST(OdometryCheck, RejectsBadConfig) {
  OdometryCheckConfig c;
  c.acceleration_sigma = 0.0;
  EXPECT_THROW(OdometryCheck{c}, std::invalid_argument);
  c = {};
  c.max_rejections_in_row = 0;
  EXPECT_THROW(OdometryCheck{c}, std::invalid_argument);
  c = {};
  c.gate_confidence = 1.0;
  EXPECT_THROW(OdometryCheck{c}, std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
