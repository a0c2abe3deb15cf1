#pragma once
// One reading interface for every drive on disk: a KITTI raw drive, a KITTI odometry sequence,
// or a simulated drive (which is written as a KITTI raw drive). Frames are indexed by the LiDAR
// scans; images and ground truth are looked up for the same index.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/geometry/pose.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/point_cloud.h"

namespace pidloc {

// The front colour camera (KITTI camera 2), rectified.
struct CameraRig {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // intrinsics of the rectified image
  // LiDAR point -> rectified camera-2 frame (x right, y down, z forward), including the
  // baseline of camera 2 to camera 0 and the rectifying rotation.
  Pose3 velo_to_camera = Pose3::Identity();
  cv::Size image_size;
};

class Sequence {
 public:
  virtual ~Sequence() = default;

  // Detects the layout of `path`: a raw drive (velodyne_points/ and oxts/, calibration in the
  // parent folder) or an odometry sequence (velodyne/ and calib.txt). DataError otherwise.
  // With `max_frames`, only the first max_frames frames are the sequence: the file lists are
  // checked whole, but OXTS packets are read for those frames alone, so that a short run is not
  // stopped by a bad packet far beyond it.
  static std::unique_ptr<Sequence> open(const std::filesystem::path& path,
                                        std::size_t max_frames = 0);

  virtual std::string layout() const = 0;  // "kitti_raw" or "kitti_odometry"
  const std::filesystem::path& path() const { return path_; }
  std::size_t size() const { return scan_files_.size(); }
  double time(std::size_t frame) const { return times_.at(frame); }
  const std::vector<double>& times() const { return times_; }

  PointCloud scan(std::size_t frame) const;
  const std::filesystem::path& scanPath(std::size_t frame) const { return scan_files_.at(frame); }
  // The rectified colour image of `frame`; DataError when it is missing or unreadable.
  cv::Mat image(std::size_t frame) const;
  bool hasImage(std::size_t frame) const;
  const CameraRig& camera() const { return camera_; }

  // Ground-truth LiDAR poses in the sequence's map frame, one per frame, when the sequence has
  // them (OXTS for raw drives: East-North-Up at the first packet; poses/XX.txt for odometry).
  const std::optional<std::vector<Pose3>>& groundTruth() const { return ground_truth_; }
  // Rectified camera 0 from the LiDAR, in both layouts: the body of the odometry benchmark's
  // poses/XX.txt. A LiDAR trajectory T becomes B T B^-1 in that frame.
  const Pose3& camera0FromLidar() const { return camera0_from_lidar_; }
  // Raw drives only: the OXTS packet of every frame (the GNSS/INS the ground truth comes from).
  const std::optional<std::vector<OxtsPacket>>& oxts() const { return oxts_; }
  // The IMU (vehicle) frame from the LiDAR, T_imu_velo: from calib_imu_to_velo.txt (for an
  // odometry sequence, one beside calib.txt, else KITTI's raw calibration of 2011_09_26, since
  // the sequences are cut from raw drives of the same car).
  const std::optional<Pose3>& vehicleFromLidar() const { return vehicle_from_lidar_; }

 protected:
  Sequence() = default;
  std::filesystem::path path_;
  std::vector<std::filesystem::path> scan_files_;
  std::vector<std::filesystem::path> image_files_;  // same index as scans; may not exist
  std::vector<double> times_;
  CameraRig camera_;
  std::optional<std::vector<Pose3>> ground_truth_;
  Pose3 camera0_from_lidar_ = Pose3::Identity();
  std::optional<std::vector<OxtsPacket>> oxts_;
  std::optional<Pose3> vehicle_from_lidar_;
};

// The sorted files with `extension` in `folder`; a missing or empty folder is a DataError.
std::vector<std::filesystem::path> listFrames(const std::filesystem::path& folder,
                                              const std::string& extension);

}  // namespace pidloc
