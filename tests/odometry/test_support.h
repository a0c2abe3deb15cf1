#pragma once
// Shared inputs of the odometry tests: the six real KITTI Velodyne scans, read once.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "pidloc/geometry/lie.h"
#include "pidloc/io/point_cloud.h"

namespace pidloc::odometry::testing {

inline const std::filesystem::path kScanFolder =
    std::filesystem::path(PIDLOC_SHARED_DATA) / "kitti_velodyne_scans";

inline std::filesystem::path realScanPath(int index) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d.bin", index);
  return kScanFolder / name;
}

inline const std::vector<PointCloud>& realScans() {
  static const std::vector<PointCloud> scans = [] {
    std::vector<PointCloud> out;
    for (int i = 0; i < 6; ++i) out.push_back(readVelodyneScan(realScanPath(i)));
    return out;
  }();
  return scans;
}

inline std::vector<Eigen::Vector3d> toDouble(const PointCloud& cloud) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points) points.push_back(p.cast<double>());
  return points;
}

inline std::vector<Eigen::Vector3d> transformed(const std::vector<Eigen::Vector3d>& points,
                                                const Pose3& transform) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.push_back(transform * p);
  return out;
}

// A motion of the kind a car makes in 0.1 s, with every DoF excited.
inline Pose3 knownMotion() {
  Vector6d xi;
  xi << 0.9, -0.15, 0.04, 0.004, -0.006, 0.035;  // m; rad (0.2, 0.3, 2 deg)
  return expSE3(xi);
}

inline double rotationErrorDeg(const Pose3& a, const Pose3& b) {
  return logSO3(a.linear().transpose() * b.linear()).norm() * 180.0 / M_PI;
}

}  // namespace pidloc::odometry::testing
