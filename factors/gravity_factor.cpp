#include "pidloc/factors/gravity_factor.h"

#include <cmath>
#include <stdexcept>

#include "pidloc/geometry/lie.h"

namespace pidloc {
namespace {
Eigen::Vector3d unitUp(const Eigen::Vector3d& up) {
  validateFinite(up, "GravityFactor measured up direction");
  const double norm = up.norm();
  if (!(norm > 1e-9)) {
    throw std::invalid_argument("GravityFactor: the measured up direction is the zero vector");
  }
  return up / norm;
}

GaussianNoise<2> isotropic(double sigma_rad) {
  if (!(sigma_rad > 0.0) || !std::isfinite(sigma_rad)) {
    throw std::invalid_argument("GravityFactor: sigma must be finite and > 0 radians, got " +
                                std::to_string(sigma_rad));
  }
  return GaussianNoise<2>::fromSigmas(Eigen::Vector2d::Constant(sigma_rad));
}
}  // namespace

GravityFactor::GravityFactor(const Eigen::Vector3d& measured_up, const RobustNoise<2>& noise)
    : UnaryPoseFactor(noise), measured_up_(unitUp(measured_up)) {
  // Any unit vector not parallel to u_m starts the basis; the least aligned axis is safest.
  Eigen::Index axis = 0;
  measured_up_.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d b1 =
      measured_up_.cross(Eigen::Vector3d::Unit(axis)).normalized();  // orthogonal to u_m
  basis_.col(0) = b1;
  basis_.col(1) = measured_up_.cross(b1);
}

GravityFactor::GravityFactor(const Eigen::Vector3d& measured_up, double sigma_rad,
                             const MEstimator& estimator)
    : GravityFactor(measured_up, RobustNoise<2>(isotropic(sigma_rad), estimator)) {}

Eigen::Vector2d GravityFactor::error(const Pose3& x, Jacobian* H) const {
  const Eigen::Vector3d u = upInBody(x.linear());
  if (H) {
    H->setZero();
    H->rightCols<3>() = basis_.transpose() * skew(u);
  }
  return basis_.transpose() * u;
}

}  // namespace pidloc
