#include "pidloc/factors/pose_manifold.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pidloc/factors/gaussian_noise.h"

namespace pidloc {
namespace {

Eigen::Quaterniond quaternionOf(const double* x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized();
}

// The manifold's parameters are a quaternion, so Plus and Minus stay in quaternions rather than
// going through geometry/lie.h's expSO3 / logSO3 and a matrix: that would cost two conversions
// per call and lose the short-way-round choice of the double cover that Minus needs. The two
// agree (tests/factors/pose_manifold_test.cpp checks Plus against retract()).
// Unit quaternion of the full-angle rotation vector theta.
Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle < 1e-10) {
    return Eigen::Quaterniond(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z()).normalized();
  }
  const Eigen::Vector3d v = std::sin(0.5 * angle) / angle * theta;
  return Eigen::Quaterniond(std::cos(0.5 * angle), v.x(), v.y(), v.z());
}

// Full-angle rotation vector of a unit quaternion, taking the short way round.
Eigen::Vector3d quaternionLog(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  const double sin_half = q.vec().norm();
  if (sin_half < 1e-10) return 2.0 * q.vec() / q.w();
  return 2.0 * std::atan2(sin_half, q.w()) / sin_half * q.vec();
}

}  // namespace

Pose3 poseFromParameters(const double* x) {
  Pose3 pose = Pose3::Identity();
  pose.linear() = quaternionOf(x).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x[0], x[1], x[2]);
  return pose;
}

void poseToParameters(const Pose3& pose, double* x) {
  const Eigen::Quaterniond q(pose.linear());
  Eigen::Map<Eigen::Vector3d>{x} = pose.translation();
  Eigen::Map<Eigen::Vector4d>{x + 3} = q.normalized().coeffs();  // x y z w
}

void validatePose(const Pose3& pose, const char* what) {
  validateFinite(pose.matrix(), what);
  if (!isRotation(pose.linear(), 1e-6)) {
    throw std::invalid_argument(std::string(what) +
                                ": expected an orthonormal rotation with det +1");
  }
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  Eigen::Map<const Eigen::Vector3d> p(x), d_p(delta), d_theta(delta + 3);
  Eigen::Map<Eigen::Vector3d>{x_plus_delta} = p + d_p;
  Eigen::Map<Eigen::Vector4d>{x_plus_delta + 3} =
      (quaternionOf(x) * quaternionExp(d_theta)).normalized().coeffs();
  return true;
}

PoseAmbientMatrix posePlusJacobian(const double* x) {
  // d (q * (1, d/2)) / d d = 0.5 q * (0, e_i): vector part 0.5 (w I + [u]x), scalar -0.5 u^T.
  const Eigen::Quaterniond q = quaternionOf(x);
  PoseAmbientMatrix j = PoseAmbientMatrix::Zero();
  j.block<3, 3>(0, 0).setIdentity();
  j.block<3, 3>(3, 3) = 0.5 * (q.w() * Eigen::Matrix3d::Identity() + skew(q.vec()));
  j.block<1, 3>(6, 3) = -0.5 * q.vec().transpose();
  return j;
}

PoseLiftMatrix poseMinusJacobian(const double* x) {
  // Log(q^-1 (q + dq)) ~= 2 vec(q^* dq) = 2 ((w I - [u]x) dv - u dw).
  const Eigen::Quaterniond q = quaternionOf(x);
  PoseLiftMatrix j = PoseLiftMatrix::Zero();
  j.block<3, 3>(0, 0).setIdentity();
  j.block<3, 3>(3, 3) = 2.0 * (q.w() * Eigen::Matrix3d::Identity() - skew(q.vec()));
  j.block<3, 1>(3, 6) = -2.0 * q.vec();
  return j;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<PoseAmbientMatrix>{jacobian} = posePlusJacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<const Eigen::Vector3d> p_y(y), p_x(x);
  Eigen::Map<Eigen::Vector3d>{y_minus_x} = p_y - p_x;
  Eigen::Map<Eigen::Vector3d>{y_minus_x + 3} =
      quaternionLog(quaternionOf(x).conjugate() * quaternionOf(y));
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<PoseLiftMatrix>{jacobian} = poseMinusJacobian(x);
  return true;
}

}  // namespace pidloc
