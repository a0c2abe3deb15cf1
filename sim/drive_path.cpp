#include "pidloc/sim/drive_path.h"

#include <fmt/format.h>

#include <stdexcept>

namespace pidloc::sim {

DrivePath drivePathFromKitti(const Trajectory& camera_trajectory, const std::vector<double>& times,
                             std::size_t start, std::size_t frames, double initial_heading,
                             const KittiRig& rig) {
  if (frames == 0) throw std::invalid_argument("a drive needs at least one frame");
  if (start + frames > camera_trajectory.size()) {
    throw std::invalid_argument(fmt::format("frames {}..{} requested from a trajectory of {} poses",
                                            start, start + frames - 1, camera_trajectory.size()));
  }
  if (!times.empty() && times.size() != camera_trajectory.size()) {
    throw std::invalid_argument(
        fmt::format("{} times for {} poses", times.size(), camera_trajectory.size()));
  }
  // x_c0 = T_c0_imu x_imu, through the LiDAR.
  const Pose3 c0_from_imu = rig.velo_to_cam.transform() * rig.imuToVelodyne();
  const Pose3 imu_from_c0 = c0_from_imu.inverse();
  DrivePath path;
  // The IMU sits this far below camera 0 when the vehicle is level.
  path.imu_height = kKittiCameraHeight - imu_from_c0.translation().z();

  Pose3 map_from_imu0 = Pose3::Identity();
  map_from_imu0.linear() =
      Eigen::AngleAxisd(initial_heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  map_from_imu0.translation() = Eigen::Vector3d(0.0, 0.0, path.imu_height);
  const Pose3 first_inverse = camera_trajectory.poses[start].inverse();
  for (std::size_t i = start; i < start + frames; ++i) {
    const Pose3 c0_motion = first_inverse * camera_trajectory.poses[i];
    path.imu_poses.push_back(map_from_imu0 * imu_from_c0 * c0_motion * c0_from_imu);
    path.times.push_back(times.empty() ? 0.1 * double(i - start) : times[i] - times[start]);
  }
  return path;
}

}  // namespace pidloc::sim
