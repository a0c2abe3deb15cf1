#pragma once
// A synthetic drive with known accelerations, for the tests of what reads the accelerometers
// (GravityEstimator, OdometryCheck).
#include <cmath>
#include <vector>

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"
#include "pidloc/pipeline/gravity_estimator.h"

namespace pidloc {
namespace {

constexpr double kDt = 0.1;

// A car on a hilly S-bend: speed, heading, roll and pitch all change; poses at 10 Hz, and the
// accelerometer of frame k is R_k^T (a_k + g e_z) with a_k the second difference of positions
// (what a 10 Hz sampled true acceleration telescopes to).
struct Drive {
  std::vector<double> times;
  std::vector<Pose3> poses;
  std::vector<Eigen::Vector3d> specific_force;
};

Drive hillyDrive(int frames) {
  Drive d;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kDt;
    Pose3 pose = Pose3::Identity();
    pose.translation() =
        Eigen::Vector3d(8.0 * t + 0.6 * t * t, 20.0 * std::sin(0.25 * t), 3.0 * std::sin(0.2 * t));
    pose.linear() =
        rotationFromRollPitchYaw(0.04 * std::sin(0.7 * t), -0.06 * std::cos(0.3 * t), 0.5 * t);
    d.times.push_back(t);
    d.poses.push_back(pose);
  }
  for (int k = 0; k < frames; ++k) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    if (k > 0 && k + 1 < frames) {
      a = (d.poses[k + 1].translation() - 2.0 * d.poses[k].translation() +
           d.poses[k - 1].translation()) /
          (kDt * kDt);
    }
    d.specific_force.push_back(d.poses[k].linear().transpose() *
                               (a + Eigen::Vector3d(0, 0, GravityEstimator::kStandardGravity)));
  }
  return d;
}

}  // namespace
}  // namespace pidloc
