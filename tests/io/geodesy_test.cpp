#include "pidloc/io/geodesy.h"

#include "pidloc/io/oxts.h"
#include "test_support.h"

namespace pidloc {
namespace {

OxtsPacket realPacket() {
  return readOxtsPacket(testing::rawDrive() / "oxts" / "data" / "0000000000.txt");
}

TEST(Mercator, DevkitScaleAndProjectionOfTheRealPacket) {
  const OxtsPacket p = realPacket();
  const double scale = mercatorScale(p.lat);
  EXPECT_NEAR(scale, 0.6558613736316692, 1e-15);
  const Eigen::Vector2d m = latLonToMercator(p.lat, p.lon, scale);
  EXPECT_NEAR(m.x(), 615789.3313814249, 1e-6);
  EXPECT_NEAR(m.y(), 4117109.179554305, 1e-6);
  const std::vector<Pose3> poses = kittiDevkitPoses({p, p});
  EXPECT_LT((poses[0].matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-9);
}

TEST(Enu, OriginMapsToZeroAndMercatorAgreesLocally) {
  const OxtsPacket p = realPacket();
  const LocalEnuFrame enu({p.lat, p.lon, p.alt});
  EXPECT_LT(enu.toEnu({p.lat, p.lon, p.alt}).norm(), 1e-9);
  // 100 m north-east: scaled Mercator and ENU agree to the devkit's own accuracy (~0.5 %).
  const GeodeticPoint q{p.lat + 0.0009, p.lon + 0.0012, p.alt};
  const Eigen::Vector3d e = enu.toEnu(q);
  const double scale = mercatorScale(p.lat);
  const Eigen::Vector2d dm =
      latLonToMercator(q.lat, q.lon, scale) - latLonToMercator(p.lat, p.lon, scale);
  EXPECT_GT(e.head<2>().norm(), 100.0);
  EXPECT_LT((dm - e.head<2>()).norm() / e.head<2>().norm(), 5e-3);
  const GeodeticPoint back = enu.toGeodetic(e);
  EXPECT_NEAR(back.lat, q.lat, 1e-11);
  EXPECT_NEAR(back.lon, q.lon, 1e-11);
}

TEST(Enu, LocalToOriginRotationCarriesTheLocalNorth) {
  const LocalEnuFrame enu({49.0, 8.4, 100.0});
  const GeodeticPoint far{49.02, 8.5, 100.0};  // ~7 km east: meridian convergence ~0.075 deg
  const Eigen::Vector3d north_step = enu.toEnu({far.lat + 1e-6, far.lon, far.alt}) - enu.toEnu(far);
  const Eigen::Vector3d carried = enu.localToOriginRotation(far) * Eigen::Vector3d::UnitY();
  EXPECT_LT((north_step.normalized() - carried).norm(), 1e-5);
  EXPECT_GT(std::abs(carried.x()), 1e-3) << "convergence must show at 7 km";
}

TEST(Enu, SetPoseThenPoseOfRecoversPoseWithinMillimetreAndMillidegree) {
  const OxtsPacket p = realPacket();
  const LocalEnuFrame enu({p.lat, p.lon, p.alt});
  for (double d : {0.0, 250.0, 1500.0}) {
    Pose3 pose = Pose3::Identity();
    pose.linear() = rotationFromRollPitchYaw(0.02, -0.01, 2.0 - d * 1e-3);
    pose.translation() << d, -0.7 * d, 3.0;
    OxtsPacket packet = p;
    enu.setPose(pose, &packet);
    const Pose3 back = enu.poseOf(packet);
    EXPECT_LT((back.translation() - pose.translation()).norm(), 1e-3);
    const double angle = Eigen::AngleAxisd(back.linear().transpose() * pose.linear()).angle();
    EXPECT_LT(angle * 180.0 / M_PI, 1e-3);
  }
}

TEST(Enu, RealPacketPoseHasItsHeading) {
  const OxtsPacket p = realPacket();
  const LocalEnuFrame enu({p.lat, p.lon, p.alt});
  const Pose3 pose = enu.poseOf(p);
  EXPECT_NEAR(yawOf(pose.linear()), p.yaw, 1e-9);
  EXPECT_LT(pose.translation().norm(), 1e-9);
}

}  // namespace
}  // namespace pidloc
