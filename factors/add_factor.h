#pragma once
// addFactor: how a pidloc factor goes into a ceres::Problem. It adds the factor together with its
// own noise model's robust loss, so a factor built with a RobustNoise is robust in Ceres with no
// further step. (AddResidualBlock(factor, nullptr, x), as Ceres' examples spell it, would make
// every factor Gaussian: Ceres applies a loss only when one is passed beside the cost.)
//
//   ceres::Problem problem;
//   problem.AddParameterBlock(x, kPoseAmbientSize, new PoseManifold);
//   RobustNoise<3> noise(GaussianNoise3::fromCovariance(fix_covariance), MEstimator::huber());
//   addFactor(&problem, std::make_unique<AbsolutePoseFactor>(fix, noise), x);
//
// for a pose x (double[kPoseAmbientSize]), a fix (Pose2: map-frame x, y, yaw) and its covariance
// (Eigen::Matrix3d).
//
// The problem owns the factor and its loss afterwards, as Ceres' default Problem::Options
// (TAKE_OWNERSHIP) expect. A problem built with DO_NOT_TAKE_OWNERSHIP for losses would leak the
// loss: keep the factor and noiseModel().makeCeresLoss() yourself and pass both, as
// backend/sliding_window_smoother.cpp does.

#include <ceres/problem.h>

#include <memory>

namespace pidloc {

template <typename Factor, typename... Blocks>
ceres::ResidualBlockId addFactor(ceres::Problem* problem, std::unique_ptr<Factor> factor,
                                 Blocks*... blocks) {
  ceres::LossFunction* loss = factor->noiseModel().makeCeresLoss().release();  // null: Gaussian
  return problem->AddResidualBlock(factor.release(), loss, blocks...);
}

}  // namespace pidloc
