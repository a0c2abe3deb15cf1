#pragma once
// The vehicle's motion in the map frame, taken from a real KITTI trajectory.
//
// KITTI's ground truth gives camera-0 poses T_c0_ci (x right, y down, z forward) relative to the
// first frame. The simulated IMU (OXTS) moves so that camera 0 moves exactly that way on the real
// rig: T_map_imu(i) = T_map_imu(0) * T_imu_c0 * T_c0_ci * T_c0_imu, with T_imu_c0 from the real
// calibration and T_map_imu(0) level, at heading `initial_heading`, with the ground at z = 0.

#include <vector>

#include "pidloc/geometry/pose.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/sim/kitti_rig.h"

namespace pidloc::sim {

struct DrivePath {
  std::vector<Pose3> imu_poses;  // map frame (East-North-Up), one per frame
  std::vector<double> times;     // seconds from the first frame
  double imu_height = 0.0;       // IMU above the ground under the vehicle, metres

  std::size_t size() const { return imu_poses.size(); }
  // Ground height under the vehicle at frame i (the road surface the wheels stand on).
  double groundHeight(std::size_t i) const { return imu_poses[i].translation().z() - imu_height; }
};

// Frames [start, start + frames) of `camera_trajectory` (KITTI format, camera 0), with
// `times` (or 10 Hz when empty). Throws std::invalid_argument when the range is empty or
// exceeds the trajectory.
DrivePath drivePathFromKitti(const Trajectory& camera_trajectory, const std::vector<double>& times,
                             std::size_t start, std::size_t frames, double initial_heading,
                             const KittiRig& rig);

// KITTI's camera 0 is 1.65 m above the road (Geiger et al. 2013).
constexpr double kKittiCameraHeight = 1.65;

}  // namespace pidloc::sim
