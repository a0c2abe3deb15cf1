// Fuses one absolute (x, y, yaw) fix into a pose with Ceres, using only the installed factors.
#include <ceres/ceres.h>
#include <factors/absolute_pose_factor.h>
#include <factors/add_factor.h>
#include <factors/pose_manifold.h>
#include <factors/prior_factor.h>

#include <cmath>
#include <iostream>

int main() {
  pidloc::Pose3 start = pidloc::Pose3::Identity();
  double x[pidloc::kPoseAmbientSize];
  pidloc::poseToParameters(start, x);
  ceres::Problem problem;
  problem.AddParameterBlock(x, pidloc::kPoseAmbientSize, new pidloc::PoseManifold);
  const pidloc::Pose2 fix{3.0, -2.0, 0.5};
  pidloc::addFactor(&problem,
                    std::make_unique<pidloc::AbsolutePoseFactor>(
                        fix, Eigen::Vector3d(0.25, 0.25, 0.01).asDiagonal().toDenseMatrix()),
                    x);
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const pidloc::Pose2 solved = pidloc::toPose2(pidloc::poseFromParameters(x));
  std::cout << "solved " << solved.x << " " << solved.y << " " << solved.yaw << "\n";
  const bool ok = std::abs(solved.x - 3.0) < 1e-6 && std::abs(solved.y + 2.0) < 1e-6 &&
                  std::abs(solved.yaw - 0.5) < 1e-6;
  return ok ? 0 : 1;
}
