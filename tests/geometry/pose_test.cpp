#include "pidloc/geometry/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pidloc {
namespace {

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.0), 0.0);
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);  // (-pi, pi]
  EXPECT_NEAR(wrapAngle(2 * M_PI + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(wrapAngle(-2 * M_PI - 0.25), -0.25, 1e-12);
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::remainder(w - a, 2 * M_PI), 0.0, 1e-12);
  }
}

TEST(Yaw, ExtractedFromAnyRollAndPitch) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.9}) {
    for (double tilt : {-0.3, 0.0, 0.2}) {
      const Eigen::Matrix3d r = rotationFromRollPitchYaw(tilt, -tilt * 0.5, yaw);
      EXPECT_NEAR(yawOf(r), yaw, 1e-12);
      const Eigen::Vector3d rpy = rollPitchYawOf(r);
      EXPECT_NEAR(rpy.x(), tilt, 1e-12);
      EXPECT_NEAR(rpy.y(), -tilt * 0.5, 1e-12);
      EXPECT_NEAR(rpy.z(), yaw, 1e-12);
    }
  }
}

TEST(UpInBody, IsTheMapVerticalSeenFromTheBodyAndItsAngleTheTilt) {
  EXPECT_TRUE(upInBody(Eigen::Matrix3d::Identity()).isApprox(Eigen::Vector3d::UnitZ()));
  // A pitch of +0.3 rad (about y: the nose goes down) tips the map's up axis towards the body's
  // -x, and yaw does not move it.
  const Eigen::Matrix3d pitched = rotationFromRollPitchYaw(0.0, 0.3, 1.1);
  EXPECT_TRUE(upInBody(pitched).isApprox(Eigen::Vector3d(-std::sin(0.3), 0.0, std::cos(0.3))));
  EXPECT_NEAR(angleBetween(upInBody(pitched), Eigen::Vector3d::UnitZ()), 0.3, 1e-12);
  // Exact for tiny angles (acos of the dot product would give 0 or 1.5e-8 here), any lengths.
  EXPECT_NEAR(angleBetween(Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d(1.0, 1e-10, 0.0)), 1e-10,
              1e-20);
  EXPECT_NEAR(angleBetween(Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX()), M_PI, 1e-15);
}

TEST(Pose2, ComposeInverseBetweenAgreeWithSe3) {
  const Pose2 a{1.0, -2.0, 0.7}, b{-0.5, 3.0, -2.5};
  const Pose2 c = compose(a, b);
  const Pose3 c3 = toPose3(a) * toPose3(b);
  EXPECT_NEAR(c.x, c3.translation().x(), 1e-12);
  EXPECT_NEAR(c.y, c3.translation().y(), 1e-12);
  EXPECT_NEAR(c.yaw, yawOf(c3.linear()), 1e-12);
  const Pose2 identity = compose(a, inverse(a));
  EXPECT_NEAR(identity.vector().norm(), 0.0, 1e-12);
  const Pose2 ab = between(a, c);
  EXPECT_NEAR((ab.vector() - b.vector()).norm(), 0.0, 1e-12);
}

TEST(Pose2, ToPose3AndBackKeepsPlanarPart) {
  Pose3 p = Pose3::Identity();
  p.linear() = rotationFromRollPitchYaw(0.1, -0.05, 1.2);
  p.translation() << 3, 4, 5;
  const Pose2 q = toPose2(p);
  EXPECT_DOUBLE_EQ(q.x, 3);
  EXPECT_DOUBLE_EQ(q.y, 4);
  EXPECT_NEAR(q.yaw, 1.2, 1e-12);
  EXPECT_NEAR(toPose3(q, 5.0).translation().z(), 5.0, 0);
}

TEST(Pose2, ComposeJacobiansMatchFiniteDifferences) {
  const Pose2 a{1.0, -2.0, 0.7}, b{-0.5, 3.0, -2.5};
  Eigen::Matrix3d da, db;
  composeJacobians(a, b, &da, &db);
  const double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step[k] = h;
    const Eigen::Vector3d c0 = compose(a, b).vector();
    Eigen::Vector3d ca = compose(Pose2::fromVector(a.vector() + step), b).vector() - c0;
    Eigen::Vector3d cb = compose(a, Pose2::fromVector(b.vector() + step)).vector() - c0;
    ca.z() = wrapAngle(ca.z());
    cb.z() = wrapAngle(cb.z());
    EXPECT_LT((ca / h - da.col(k)).norm(), 1e-6);
    EXPECT_LT((cb / h - db.col(k)).norm(), 1e-6);
  }
}

TEST(Rotation, NearestRotationRepairsRoundedMatrices) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-4);
  const Eigen::Matrix3d r = rotationFromRollPitchYaw(0.3, 0.2, -1.0);
  Eigen::Matrix3d m = r;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) += noise(rng);
  EXPECT_FALSE(isRotation(m, 1e-6));
  EXPECT_TRUE(isRotation(m, 1e-3));
  const Eigen::Matrix3d fixed = nearestRotation(m);
  EXPECT_TRUE(isRotation(fixed, 1e-12));
  EXPECT_LT((fixed - r).norm(), 1e-3);
  EXPECT_FALSE(isRotation(2.0 * r));
  EXPECT_FALSE(isRotation(-r));  // determinant -1
}

}  // namespace
}  // namespace pidloc
