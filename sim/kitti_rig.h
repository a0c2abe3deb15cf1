#pragma once
// KITTI's sensor rig (day 2011_09_26): the calibration a simulated drive is written with.

#include "pidloc/geometry/pose.h"
#include "pidloc/io/kitti_calibration.h"

namespace pidloc::sim {

struct KittiRig {
  CamToCamCalibration cam_to_cam;
  RigidCalibration velo_to_cam;
  RigidCalibration imu_to_velo;

  // x_velo = T * x_imu.
  Pose3 imuToVelodyne() const;
  // x_cam2_rect = T * x_velo: the rectified colour camera 2 (x right, y down, z forward).
  Pose3 velodyneToCamera2() const;
  Eigen::Matrix3d camera2Intrinsics() const;
  // The same rig with rectified images of `size` instead of 1242x375: every P_rect and S_rect
  // scaled, so a simulated drive at another resolution is still self-consistent.
  KittiRig withImageSize(int width, int height) const;
};

KittiRig kittiRig();

}  // namespace pidloc::sim
