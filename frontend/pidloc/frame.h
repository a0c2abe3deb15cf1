#pragma once
// One PIDLoc input frame: the ground image of camera 2, the LiDAR points in its field of view,
// the satellite tile and a starting pose, as the network takes them. No LibTorch: the network
// converts frames itself. `pidloc run` builds one per fix from the drive and the map
// (makeFrame); training and evaluation read them from the cross-view KITTI layout
// (frontend/training/frame_loader.h).
//
// Pose convention: p = (x, y, yaw) is the vehicle (IMU) pose in the tile frame, East-North
// metres from the tile centre, yaw counter-clockwise from East.
//
// Points: the scan is moved to the rectified camera-2 frame; points in front of the camera
// (data.min_depth..max_depth) that project inside the image are kept. None in view is a
// DataError; fewer than data.min_points is a DataError; between min_points and num_points the
// kept points are resampled with replacement up to num_points (duplicates are harmless to the
// feature comparison and keep the point dimension that Phi needs fixed); more are subsampled
// without replacement (data.point_sampling: uniformly, or evenly over range bins, below). The
// draw is seeded by the frame, so a frame always gives the same points.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/geometry/pose.h"
#include "pidloc/io/point_cloud.h"

namespace pidloc {

struct PidlocFrame {
  std::string name;
  cv::Mat ground;     // CV_32FC3 RGB, ImageNet-normalised, data.ground_width x ground_height
  cv::Mat satellite;  // CV_32FC3 RGB, ImageNet-normalised, data.satellite_size squared
  std::vector<Eigen::Vector3f> points_camera;       // rectified camera-2 frame, num_points of them
  std::vector<Eigen::Vector3f> points_vehicle;      // the same points in the IMU frame
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // camera 2 at the original image size
  int image_width = 0, image_height = 0;            // original ground image size (pixels)
  int tile_size = 512;                              // original tile size (pixels)
  double metres_per_pixel = 0.2;                    // of the original tile
  Pose2 ground_truth, initial;
};

// Turns BGR 8-bit images into the network's normalised float input of the given size.
cv::Mat normaliseImage(const cv::Mat& bgr, cv::Size size);

// The ImageNet statistics normaliseImage() takes out (RGB in [0, 1]).
extern const cv::Scalar kImageNetMean, kImageNetStd;

// The scan's points moved by `transform` (e.g. LiDAR -> rectified camera 2), as makeFrame takes
// them.
std::vector<Eigen::Vector3f> transformPoints(const PointCloud& scan,
                                             const Eigen::Isometry3d& transform);

// Builds a frame from images and points already in memory (tests, benchmarks, run-time use).
// `points_camera_all` are all scan points in the camera frame; `camera_to_vehicle` maps them
// into the IMU frame. Applies the field-of-view filter and sampling described above; `source`
// names the scan in errors.
PidlocFrame makeFrame(const PidlocDataConfig& config, const cv::Mat& ground_bgr,
                      const cv::Mat& satellite_bgr,
                      const std::vector<Eigen::Vector3f>& points_camera_all,
                      const Eigen::Matrix3d& K, const Eigen::Isometry3d& camera_to_vehicle,
                      double metres_per_pixel, const std::string& source,
                      std::uint64_t sample_seed);

}  // namespace pidloc
