#pragma once
// The sensors of the simulated KITTI car, all rendering the one World: a Velodyne HDL-64E-like
// LiDAR, the rectified front colour camera (KITTI camera 2), and a satellite orthophoto.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"
#include "pidloc/io/point_cloud.h"
#include "pidloc/sim/world.h"

namespace pidloc::sim {

struct LidarConfig {
  int beams = 64;
  double elevation_max_deg = 2.0;    // HDL-64E: +2 deg ...
  double elevation_min_deg = -24.8;  // ... to -24.8 deg
  int azimuth_steps = 2083;          // 0.173 deg at 10 Hz
  double min_range = 1.0, max_range = 120.0;
  double range_noise = 0.02;  // metres, 1 sigma
  double dropout = 0.06;      // fraction of returns lost at random
  bool random_phase = true;   // each sweep starts at a random fraction of a firing step,
                              // as a free-running HDL-64E's does
};

// What a scan's points hit, for tests that check one sensor against another.
struct LidarTruth {
  std::vector<Material> materials;
  std::vector<float> true_ranges;
};

// One sweep around `map_from_velodyne`, the sensor pose when it faces forward (mid-sweep, the
// pose KITTI's timestamps and ground truth refer to). The head turns clockwise seen from above,
// starting behind the car; a firing at sweep fraction f in [0, 1) leaves from
// map_from_velodyne * Exp((f - 0.5) * sweep_motion), so a moving car gets KITTI's motion
// distortion (sweep_motion: the SE(3) tangent (rho, phi) of one sweep's motion in the sensor
// frame; zero for a still scan). Each point is in the sensor frame of its own firing, as the
// sensor reports it (a moving sweep is distorted; frontend/odometry/deskew.h undoes that),
// reflectance by material and incidence. `noise_key` seeds the per-ray noise (same key, same scan).
PointCloud scanLidar(const World& world, const Pose3& map_from_velodyne, const LidarConfig& config,
                     std::uint64_t noise_key, LidarTruth* truth = nullptr,
                     const Vector6d& sweep_motion = Vector6d::Zero());

struct CameraConfig {
  double noise_sigma = 1.5;  // pixel noise, 8-bit units
  bool shadows = true;
};

struct CameraTruth {
  cv::Mat depth;     // CV_32F, z in the camera frame, 0 where the sky is
  cv::Mat material;  // CV_8U, Material
};

// A rectified image from the camera at `map_from_camera` (x right, y down, z forward) with
// intrinsics K, in 8-bit BGR.
cv::Mat renderCamera(const World& world, const Pose3& map_from_camera, const Eigen::Matrix3d& K,
                     cv::Size size, const CameraConfig& config, std::uint64_t noise_key,
                     CameraTruth* truth = nullptr);

// The satellite orthophoto of the area [top_left, top_left + (cols, -rows) * mpp], north up,
// degraded as real imagery is (see WorldStyle: other sun, colour shift, blur, JPEG, a small
// misregistration). 8-bit BGR. `material` (optional) gets the true material at each pixel.
cv::Mat renderSatellite(const World& world, const Eigen::Vector2d& top_left, int cols, int rows,
                        double metres_per_pixel, cv::Mat* material = nullptr);

// Sun direction (unit, map frame) from azimuth (counter-clockwise from East) and elevation.
Eigen::Vector3f sunDirection(float azimuth, float elevation);

}  // namespace pidloc::sim
