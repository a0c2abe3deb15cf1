#include "factors/absolute_pose_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc {

AbsolutePoseFactor::AbsolutePoseFactor(const Pose2& measured, const RobustNoise<3>& noise)
    : measured_(measured), noise_(noise) {
  validateFinite(measured.vector(), "AbsolutePoseFactor measurement (x, y, yaw)");
}

AbsolutePoseFactor::AbsolutePoseFactor(const Pose2& measured, const Eigen::Matrix3d& covariance)
    : AbsolutePoseFactor(measured, GaussianNoise3::fromCovariance(covariance)) {}

Eigen::Vector3d AbsolutePoseFactor::error(const Pose3& x, Jacobian* H) const {
  const Eigen::Matrix3d& r = x.linear();
  const Eigen::Vector3d e(x.translation().x() - measured_.x, x.translation().y() - measured_.y,
                          wrapAngle(yawOf(r) - measured_.yaw));
  if (H) {
    H->setZero();
    (*H)(0, 0) = 1.0;
    (*H)(1, 1) = 1.0;
    H->block<1, 3>(2, 3) = yawJacobianRightPerturbation(r);
  }
  return e;
}

Eigen::VectorXd AbsolutePoseFactor::evaluateError(const Pose3& x, Eigen::MatrixXd* H) const {
  Jacobian j;
  const Eigen::Vector3d e = error(x, H ? &j : nullptr);
  if (H) *H = j;
  return e;
}

bool AbsolutePoseFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Pose3 x = poseFromParameters(parameters[0]);
  const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
  Jacobian h;
  const Eigen::Vector3d e = error(x, want_jacobian ? &h : nullptr);
  Eigen::Map<Eigen::Vector3d>{residuals} = noise_.whiten(e);
  if (want_jacobian) {
    const Jacobian whitened = noise_.gaussian().sqrtInformation() * h;
    ambientJacobian<3>(parameters[0], whitened, jacobians[0]);
  }
  return true;
}

}  // namespace pidloc
