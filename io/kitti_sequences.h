#pragma once
// The two KITTI layouts behind Sequence::open.

#include "pidloc/io/sequence.h"

namespace pidloc {

// <date>/<drive>/{velodyne_points,image_02,oxts}/{data/,timestamps.txt}, with
// <date>/calib_{cam_to_cam,velo_to_cam,imu_to_velo}.txt beside the drive.
// Ground truth: OXTS poses in East-North-Up at the first packet, carried to the LiDAR.
class KittiRawDrive : public Sequence {
 public:
  // max_frames: as Sequence::open (0: every frame).
  KittiRawDrive(const std::filesystem::path& drive, std::size_t max_frames);
  std::string layout() const override { return "kitti_raw"; }
};

// sequences/<NN>/{calib.txt, times.txt, velodyne/, image_2/}; ground truth from
// <NN>/poses.txt or ../../poses/<NN>.txt when present, carried from camera 0 to the LiDAR.
class KittiOdometrySequence : public Sequence {
 public:
  KittiOdometrySequence(const std::filesystem::path& sequence, std::size_t max_frames);
  std::string layout() const override { return "kitti_odometry"; }
};

}  // namespace pidloc
