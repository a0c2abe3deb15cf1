#pragma once
// GravityFactor: the direction of gravity measured in the body frame -- what a vehicle's
// accelerometers see once its own acceleration is taken out -- on a 6-DoF pose state. It fixes
// roll and pitch, which neither the satellite view nor odometry holds: without it the window's
// tilt random-walks and the along-track motion leaks into height. (GTSAM's Pose3AttitudeFactor
// is the same measurement.)
//
// Measured: u_m, the map's up axis e_z expressed in the body frame (a unit vector; an
//           accelerometer at rest reads +9.81 m/s^2 along it), with an isotropic angular sigma.
// State:    T = (p, R), R body-to-map, parameter block [px py pz qx qy qz qw].
// Predicted: u(R) = R^T e_z.
// Error:    e(T) = B^T u(R), where B = [b1 b2] is an orthonormal basis of the plane orthogonal
//           to u_m, fixed at construction. e = 0 when u(R) = u_m, and |e| = sin(angle between
//           them): for small errors, the tilt error in radians about b2 and -b1.
// Residual: r = S e with S^T S = Sigma^-1, Sigma = sigma^2 I_2 by default.
// Jacobian in the tangent d = (d_p, d_theta), x [+] d = (p + d_p, R Exp(d_theta)):
//           u(R Exp(d_theta)) = Exp(-d_theta) R^T e_z = u - d_theta x u = u + [u]x d_theta, so
//           de/dd_p = 0,   de/dd_theta = B^T [u]x.
//           Rotating about u (yaw, for a level vehicle) leaves e unchanged: [u]x u = 0.
//
// Two interfaces, as AbsolutePoseFactor: ceres::CostFunction (whitened residual, ambient
// Jacobian) and GTSAM's evaluateError (unwhitened error, H = de/dd).

#include "pidloc/factors/unary_pose_factor.h"

namespace pidloc {

class GravityFactor final : public UnaryPoseFactor<GravityFactor, 2> {
 public:
  // `measured_up` need not be unit length; it is normalized. Throws std::invalid_argument for
  // a non-finite or zero vector.
  GravityFactor(const Eigen::Vector3d& measured_up, const RobustNoise<2>& noise);
  // Isotropic: `sigma_rad` is the 1-sigma tilt error (radians; throws unless finite and > 0).
  GravityFactor(const Eigen::Vector3d& measured_up, double sigma_rad,
                const MEstimator& estimator = MEstimator::none());

  const Eigen::Vector3d& measuredUp() const { return measured_up_; }

  // Unwhitened error e(x); H (2x6) = de/dd in pidloc's tangent.
  Eigen::Vector2d error(const Pose3& x, Jacobian* H = nullptr) const;

 private:
  Eigen::Vector3d measured_up_;
  Eigen::Matrix<double, 3, 2> basis_;  // B: orthonormal, orthogonal to measured_up_
};

}  // namespace pidloc
