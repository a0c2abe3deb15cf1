#include "pidloc/io/geodesy.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <stdexcept>

namespace pidloc {

LocalEnuFrame::LocalEnuFrame(const GeodeticPoint& origin)
    : origin_(origin),
      cartesian_(
          std::make_unique<GeographicLib::LocalCartesian>(origin.lat, origin.lon, origin.alt)) {}
LocalEnuFrame::~LocalEnuFrame() = default;
LocalEnuFrame::LocalEnuFrame(const LocalEnuFrame& other) : LocalEnuFrame(other.origin_) {}
LocalEnuFrame& LocalEnuFrame::operator=(const LocalEnuFrame& other) {
  if (this != &other) {
    origin_ = other.origin_;
    cartesian_ =
        std::make_unique<GeographicLib::LocalCartesian>(origin_.lat, origin_.lon, origin_.alt);
  }
  return *this;
}

Eigen::Vector3d LocalEnuFrame::toEnu(const GeodeticPoint& p) const {
  Eigen::Vector3d enu;
  cartesian_->Forward(p.lat, p.lon, p.alt, enu.x(), enu.y(), enu.z());
  return enu;
}

GeodeticPoint LocalEnuFrame::toGeodetic(const Eigen::Vector3d& enu) const {
  GeodeticPoint p;
  cartesian_->Reverse(enu.x(), enu.y(), enu.z(), p.lat, p.lon, p.alt);
  return p;
}

Eigen::Matrix3d LocalEnuFrame::localToOriginRotation(const GeodeticPoint& p) const {
  // GeographicLib: M (row-major) maps vectors in the local ENU frame at the point into the
  // origin's ENU frame: v0 = M v1.
  std::vector<double> m(9);
  double x, y, z;
  cartesian_->Forward(p.lat, p.lon, p.alt, x, y, z, m);
  Eigen::Matrix3d rotation;
  rotation << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return rotation;
}

Pose3 LocalEnuFrame::poseOf(const OxtsPacket& packet) const {
  const GeodeticPoint p{packet.lat, packet.lon, packet.alt};
  Pose3 pose = Pose3::Identity();
  pose.linear() =
      localToOriginRotation(p) * rotationFromRollPitchYaw(packet.roll, packet.pitch, packet.yaw);
  pose.translation() = toEnu(p);
  return pose;
}

void LocalEnuFrame::setPose(const Pose3& pose, OxtsPacket* packet) const {
  const GeodeticPoint p = toGeodetic(pose.translation());
  const Eigen::Vector3d rpy = rollPitchYawOf(localToOriginRotation(p).transpose() * pose.linear());
  packet->lat = p.lat;
  packet->lon = p.lon;
  packet->alt = p.alt;
  packet->roll = rpy.x();
  packet->pitch = rpy.y();
  packet->yaw = rpy.z();
}

double mercatorScale(double lat0_deg) {
  return std::cos(lat0_deg * M_PI / 180.0);
}

Eigen::Vector2d latLonToMercator(double lat_deg, double lon_deg, double scale) {
  const double mx = scale * lon_deg * M_PI * kKittiEarthRadius / 180.0;
  const double my = scale * kKittiEarthRadius * std::log(std::tan((90.0 + lat_deg) * M_PI / 360.0));
  return {mx, my};
}

std::vector<Pose3> kittiDevkitPoses(const std::vector<OxtsPacket>& packets) {
  if (packets.empty()) throw std::invalid_argument("kittiDevkitPoses: no OXTS packets");
  const double scale = mercatorScale(packets.front().lat);
  std::vector<Pose3> poses;
  Pose3 first_inverse = Pose3::Identity();
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const OxtsPacket& p = packets[i];
    Pose3 pose = Pose3::Identity();
    const Eigen::Vector2d m = latLonToMercator(p.lat, p.lon, scale);
    pose.translation() << m.x(), m.y(), p.alt;
    pose.linear() = rotationFromRollPitchYaw(p.roll, p.pitch, p.yaw);
    if (i == 0) first_inverse = pose.inverse();
    poses.push_back(first_inverse * pose);
  }
  return poses;
}

}  // namespace pidloc
