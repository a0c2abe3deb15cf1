#pragma once
// Tiny networks and synthetic frames: every test here runs in well under a second.
#include <random>
#include <string>

#include "pidloc/frontend/pidloc/frame.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"

namespace pidloc::testing {

inline PidlocConfig tinyConfig(const std::string& branches = "PID", const std::string& head = "spe",
                               bool pe = true, const std::string& extra = "") {
  const std::string yaml = R"(
data:
  ground_width: 32
  ground_height: 16
  satellite_size: 32
  tile_size: 64
  tile_metres_per_pixel: 0.5
  num_points: 16
  min_points: 4
network:
  encoder_depth: 3
  encoder_widths: [4, 8, 8]
  encoder_convs: [1, 1, 1]
  feature_dims: [4, 4, 4]
  branches: )" + branches + R"(
  pose_head: )" + head + R"(
  positional_encoding: )" + (pe ? "true" : "false") +
                           R"(
  iterations: 2
  head_channels: 4
  point_mlp: [8, 4, 2]
  pe_dims: [4, 8, 8]
  psi_dims: [8, 8]
train:
  batch_size: 2
  learning_rate: 0.001
  seed: 3
)" + extra;
  return parsePidlocConfig(yaml, "<tiny>");
}

// Camera looking along the vehicle's x axis: x_cam = -y_veh, y_cam = -z_veh, z_cam = x_veh.
inline Eigen::Isometry3d cameraToVehicle() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  return t;
}

inline Eigen::Matrix3d tinyK() {
  Eigen::Matrix3d k;
  k << 30, 0, 31.5, 0, 30, 15.5, 0, 0, 1;
  return k;
}

inline cv::Mat randomImage(int w, int h, std::uint64_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 255);
  return m;
}

// Camera-frame points spread over the view, 3..20 m ahead.
inline std::vector<Eigen::Vector3f> viewPoints(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> depth(3.0f, 20.0f), s(-0.45f, 0.45f);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < n; ++i) {
    const float z = depth(rng);
    p.emplace_back(s(rng) * z * 2.0f, s(rng) * z * 1.0f, z);
  }
  return p;
}

inline PidlocFrame tinyFrame(const PidlocConfig& c, std::uint64_t seed,
                             const Pose2& initial = {1.5, -2.0, 0.3}) {
  PidlocFrame f =
      makeFrame(c.data, randomImage(64, 32, seed), randomImage(64, 64, seed + 1),
                viewPoints(40, seed + 2), tinyK(), cameraToVehicle(), 0.5, "<tiny>", seed);
  f.ground_truth = {0.0, 0.0, 0.2};
  f.initial = initial;
  return f;
}

}  // namespace pidloc::testing
