#include "pidloc/factors/absolute_pose_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc {

AbsolutePoseFactor::AbsolutePoseFactor(const Pose2& measured, const RobustNoise<3>& noise)
    : UnaryPoseFactor(noise), measured_(measured) {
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

}  // namespace pidloc
