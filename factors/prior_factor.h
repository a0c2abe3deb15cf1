#pragma once
// PriorFactor: a full 6-DoF prior on one pose (the first pose of a trajectory, or any pose whose
// distribution is known).
//
// Measured: T_m = (t_m, R_m) with a 6x6 covariance Sigma in pidloc's tangent (d_p, d_theta).
// Error:    e(T) = localCoordinates(T_m, T) = [ t - t_m ; Log(R_m^T R) ]
//           i.e. T = T_m [+] e, so Sigma is the covariance of T around T_m exactly as lie.h
//           defines pose covariances.
// Residual: r = S e, S^T S = Sigma^-1.
// Jacobian: de/dd_p = [I; 0],  de/dd_theta = [0; Jr^-1(e_theta)].

#include "pidloc/factors/unary_pose_factor.h"

namespace pidloc {

class PriorFactor final : public UnaryPoseFactor<PriorFactor, 6> {
 public:
  PriorFactor(const Pose3& measured, const RobustNoise<6>& noise);
  PriorFactor(const Pose3& measured, const Matrix6d& covariance);

  const Pose3& measured() const { return measured_; }

  // Unwhitened error e(x); H (6x6) = de/dd in pidloc's tangent.
  Vector6d error(const Pose3& x, Jacobian* H = nullptr) const;

 private:
  Pose3 measured_;
};

}  // namespace pidloc
