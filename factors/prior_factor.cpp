#include "pidloc/factors/prior_factor.h"

namespace pidloc {

PriorFactor::PriorFactor(const Pose3& measured, const RobustNoise<6>& noise)
    : UnaryPoseFactor(noise), measured_(measured) {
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

}  // namespace pidloc
