#pragma once
// The marginal covariance of one pose in a user's ceres::Problem, in pidloc's tangent
// (d_p, d_theta) (pose_manifold.h): the pose block of (J^T J)^-1, J the whitened Jacobian of
// every residual at the problem's current values, robust losses applied (Ceres' corrected
// Jacobian). This is what a fix's chi-square gate needs as the prediction's covariance, and what
// AbsolutePoseFactor's covariance is compared with.
//
// `pose_blocks` lists the problem's parameter blocks to keep (each a pose of kPoseAmbientSize
// values with a PoseManifold); `index` picks the pose among them. The others are held fixed at
// their values (conditioned on), as Ceres' EvaluateOptions::parameter_blocks does. A sparse
// LDL^T of J^T J costs O(N) for a chain of N poses; where it is singular (an unobserved
// direction) a pseudo-inverse of the dense Hessian is used.

#include <ceres/problem.h>

#include <vector>

#include "pidloc/geometry/lie.h"

namespace pidloc {

Matrix6d poseMarginalCovariance(ceres::Problem* problem, const std::vector<double*>& pose_blocks,
                                std::size_t index);

}  // namespace pidloc
