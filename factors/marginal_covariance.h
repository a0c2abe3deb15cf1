#pragma once
// The marginal covariance of one pose in a user's ceres::Problem, in pidloc's tangent
// (d_p, d_theta) (pose_manifold.h): the pose block of (J^T J)^-1, J the whitened Jacobian of
// every residual at the problem's current values, robust losses applied (Ceres' corrected
// Jacobian). This is what a fix's chi-square gate needs as the prediction's covariance, and what
// AbsolutePoseFactor's covariance is compared with.
//
// `pose_blocks` lists the problem's parameter blocks to keep (each a pose of kPoseAmbientSize
// values with a PoseManifold); `index` picks the pose among them. The others are held fixed at
// their values (conditioned on), as Ceres' EvaluateOptions::parameter_blocks does. A listed
// block that the problem holds constant (SetParameterBlockConstant, e.g. the first pose of a
// graph without a prior) is known exactly: it is conditioned on in the same way, and its own
// marginal is zero. A sparse LDL^T of J^T J costs O(N) for a chain of N poses; where it is
// singular (a direction nothing observes) a pseudo-inverse of the dense Hessian is used, which
// costs O(N^3).
//
// Throws std::out_of_range for an index beyond `pose_blocks`, std::invalid_argument for a block
// the problem lacks or one whose tangent is not a pose's.

#include <ceres/problem.h>

#include <vector>

#include "pidloc/geometry/lie.h"

namespace pidloc {

Matrix6d poseMarginalCovariance(ceres::Problem* problem, const std::vector<double*>& pose_blocks,
                                std::size_t index);

}  // namespace pidloc
