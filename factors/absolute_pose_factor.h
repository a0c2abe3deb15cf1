#pragma once
// AbsolutePoseFactor: a 3-DoF map-frame fix (x, y, yaw) -- what PIDLoc measures from a
// satellite image -- on a 6-DoF pose state.
//
// Measured: z = (x_m, y_m, yaw_m) in the map frame, with a 3x3 covariance Sigma in that order.
// State:    T = (p, R), parameter block [px py pz qx qy qz qw] (factors/pose_manifold.h).
// Error:    e(T) = ( p_x - x_m,  p_y - y_m,  wrap(yaw(R) - yaw_m) ),  yaw(R) = atan2(R10, R00).
//           Height, roll and pitch do not enter: the satellite view cannot see them, and odometry
//           keeps them.
// Residual: r = S e with S^T S = Sigma^-1 (the noise model's whitening).
// Jacobian in the tangent d = (d_p, d_theta), x [+] d = (p + d_p, R Exp(d_theta)):
//           de/dd_p     = [1 0 0; 0 1 0; 0 0 0]
//           de/dd_theta = [0; 0; d yaw / d theta]   (yawJacobianRightPerturbation(R))
// The wrap makes e continuous across +-pi except at the antipode of the measurement, where the
// cost is at its maximum and the Jacobian is still the right one.
//
// Two interfaces: ceres::CostFunction (whitened residual, ambient Jacobian via pose_manifold.h)
// and GTSAM's evaluateError (unwhitened error, H = de/dd in the tangent above).

#include "pidloc/factors/unary_pose_factor.h"

namespace pidloc {

class AbsolutePoseFactor final : public UnaryPoseFactor<AbsolutePoseFactor, 3> {
 public:
  // Throws std::invalid_argument for a non-finite measurement.
  AbsolutePoseFactor(const Pose2& measured, const RobustNoise<3>& noise);
  // Gaussian noise from a 3x3 covariance (validated: finite, symmetric positive definite).
  AbsolutePoseFactor(const Pose2& measured, const Eigen::Matrix3d& covariance);

  const Pose2& measured() const { return measured_; }

  // Unwhitened error e(x); H (3x6) = de/dd in pidloc's tangent.
  Eigen::Vector3d error(const Pose3& x, Jacobian* H = nullptr) const;

 private:
  Pose2 measured_;
};

}  // namespace pidloc
