#pragma once
// pidloc's pose tangent against GTSAM's, for the adapters in this folder (no GTSAM needed here).
//
// pidloc (geometry/lie.h): x [+] (d_p, d_theta) = (p + d_p, R Exp(d_theta)): translation first,
// perturbed in the map frame; rotation in the body frame.
// GTSAM's Pose3: x.retract([w; v]) = x * Exp([w; v]) ~ (p + R v, R Exp(w)) to first order:
// rotation first, both in the body frame.
// So to first order d_theta = w and d_p = R v, i.e. the pidloc tangent is J times GTSAM's with
//   J = [ 0  R ]      (rows d_p, d_theta; columns w, v)
//       [ I  0 ],
// a factor's Jacobian becomes H_gtsam = H_pidloc J, and a pose covariance in pidloc's tangent
// becomes J^-1 Sigma J^-T in GTSAM's (J^-1 = [0 I; R^T 0]). First order is all that Jacobians
// and covariances need, whether GTSAM retracts with Expmap or Cayley.

#include "pidloc/geometry/lie.h"

namespace pidloc {

// d(pidloc tangent) / d(GTSAM tangent) at `pose`.
inline Matrix6d pidlocFromGtsamTangent(const Pose3& pose) {
  Matrix6d J = Matrix6d::Zero();
  J.topRightCorner<3, 3>() = pose.linear();
  J.bottomLeftCorner<3, 3>().setIdentity();
  return J;
}

// A Jacobian with respect to pidloc's tangent, as GTSAM's evaluateError wants it.
template <int Rows>
Eigen::Matrix<double, Rows, 6> gtsamJacobian(const Eigen::Matrix<double, Rows, 6>& pidloc_jacobian,
                                             const Pose3& pose) {
  return pidloc_jacobian * pidlocFromGtsamTangent(pose);
}

// A pose covariance in pidloc's tangent, in GTSAM's (for gtsam::noiseModel or Marginals).
inline Matrix6d gtsamCovariance(const Matrix6d& pidloc_covariance, const Pose3& pose) {
  Matrix6d inverse = Matrix6d::Zero();
  inverse.topRightCorner<3, 3>().setIdentity();
  inverse.bottomLeftCorner<3, 3>() = pose.linear().transpose();
  return inverse * pidloc_covariance * inverse.transpose();
}

}  // namespace pidloc
