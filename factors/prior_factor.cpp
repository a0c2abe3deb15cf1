#include "factors/prior_factor.h"

namespace pidloc {

PriorFactor::PriorFactor(const Pose3& measured, const RobustNoise<6>& noise)
    : measured_(measured), noise_(noise) {
  validatePose(measured, "PriorFactor measurement");
}

PriorFactor::PriorFactor(const Pose3& measured, const Matrix6d& covariance)
    : PriorFactor(measured, GaussianNoise6::fromCovariance(covariance)) {}

Vector6d PriorFactor::error(const Pose3& x, Jacobian* H) const {
  const Vector6d e = localCoordinates(measured_, x);
  if (H) {
    H->setZero();
    H->block<3, 3>(0, 0).setIdentity();
    H->block<3, 3>(3, 3) = rightJacobianInverseSO3(e.tail<3>());
  }
  return e;
}

Eigen::VectorXd PriorFactor::evaluateError(const Pose3& x, Eigen::MatrixXd* H) const {
  Jacobian j;
  const Vector6d e = error(x, H ? &j : nullptr);
  if (H) *H = j;
  return e;
}

bool PriorFactor::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const Pose3 x = poseFromParameters(parameters[0]);
  const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
  Jacobian h;
  const Vector6d e = error(x, want_jacobian ? &h : nullptr);
  const Matrix6d& s = noise_.gaussian().sqrtInformation();
  Eigen::Map<Vector6d>{residuals} = s * e;
  if (want_jacobian) ambientJacobian<6>(parameters[0], Jacobian(s * h), jacobians[0]);
  return true;
}

}  // namespace pidloc
