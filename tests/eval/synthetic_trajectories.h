#pragma once
// Trajectories with known geometry for the metric tests.

#include <cmath>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc::eval::testing {

inline Pose3 makePose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position) {
  Pose3 pose = Pose3::Identity();
  pose.linear() = rotation;
  pose.translation() = position;
  return pose;
}

inline Eigen::Matrix3d rotationAbout(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// A climbing, turning, pitching path: no two of its positions are collinear with a third, so
// rotation, translation and scale of an alignment are all determined.
inline std::vector<Pose3> helix(std::size_t count) {
  std::vector<Pose3> poses;
  for (std::size_t i = 0; i < count; ++i) {
    const double a = 0.1 * static_cast<double>(i);
    const Eigen::Matrix3d r = rotationAbout(Eigen::Vector3d::UnitZ(), a) *
                              rotationAbout(Eigen::Vector3d::UnitY(), 0.2 * std::sin(a));
    poses.push_back(makePose(r, {10.0 * std::cos(a), 10.0 * std::sin(a), 0.5 * a}));
  }
  return poses;
}

// Identity orientation, `step` metres a pose along +z (KITTI's forward axis).
inline std::vector<Pose3> straightLine(std::size_t count, double step) {
  std::vector<Pose3> poses;
  for (std::size_t i = 0; i < count; ++i) {
    poses.push_back(
        makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, step * static_cast<double>(i)}));
  }
  return poses;
}

}  // namespace pidloc::eval::testing
