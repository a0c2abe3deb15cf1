#pragma once
// From OXTS geodetic readings to poses, two ways:
//  - LocalEnuFrame: the map frame of pidloc, East-North-Up tangent at a geodetic origin
//    (GeographicLib::LocalCartesian, exact on the WGS84 ellipsoid). Orientations are carried from
//    the vehicle's local ENU frame into the origin's, so meridian convergence is accounted for.
//  - the KITTI devkit's convention (convertOxtsToPose.m): a Mercator projection scaled by
//    cos(lat0), poses relative to the first one. Kept to reproduce devkit numbers exactly.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "pidloc/geometry/pose.h"
#include "pidloc/io/oxts.h"

namespace GeographicLib {
class LocalCartesian;
}

namespace pidloc {

struct GeodeticPoint {
  double lat = 0;  // degrees
  double lon = 0;  // degrees
  double alt = 0;  // metres above the WGS84 ellipsoid
};

class LocalEnuFrame {
 public:
  explicit LocalEnuFrame(const GeodeticPoint& origin);
  ~LocalEnuFrame();
  LocalEnuFrame(const LocalEnuFrame& other);
  LocalEnuFrame& operator=(const LocalEnuFrame& other);

  const GeodeticPoint& origin() const { return origin_; }
  Eigen::Vector3d toEnu(const GeodeticPoint& point) const;
  GeodeticPoint toGeodetic(const Eigen::Vector3d& enu) const;
  // Rotation taking vectors in the local ENU frame at `point` into the origin's ENU frame.
  Eigen::Matrix3d localToOriginRotation(const GeodeticPoint& point) const;

  // The IMU pose of a packet in this frame: R = M * Rz(yaw) Ry(pitch) Rx(roll), t = ENU(lat, lon,
  // alt).
  Pose3 poseOf(const OxtsPacket& packet) const;
  // The inverse: fills lat/lon/alt/roll/pitch/yaw of `packet` so that poseOf(packet) == pose.
  void setPose(const Pose3& pose, OxtsPacket* packet) const;

 private:
  GeodeticPoint origin_;
  std::unique_ptr<GeographicLib::LocalCartesian> cartesian_;
};

// KITTI devkit (latToScale.m, latlonToMercator.m, convertOxtsToPose.m).
constexpr double kKittiEarthRadius = 6378137.0;
double mercatorScale(double lat0_deg);
Eigen::Vector2d latLonToMercator(double lat_deg, double lon_deg, double scale);
// Poses of the packets relative to the first one, as the devkit computes them.
std::vector<Pose3> kittiDevkitPoses(const std::vector<OxtsPacket>& packets);

}  // namespace pidloc
