#include "pidloc/geometry/lie.h"

#include <cmath>

namespace pidloc {
namespace {
// Below this angle the closed forms lose precision and their Taylor expansions take over.
constexpr double kSmallAngle = 1e-6;
}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(),  //
      w.z(), 0, -w.x(),   //
      -w.y(), w.x(), 0;
  return s;
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  const Eigen::Matrix3d w = skew(theta);
  if (angle < kSmallAngle) return Eigen::Matrix3d::Identity() + w + 0.5 * w * w;
  return Eigen::Matrix3d::Identity() + std::sin(angle) / angle * w +
         (1.0 - std::cos(angle)) / (angle * angle) * w * w;
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& rotation) {
  // Through the quaternion: stable near 0 and near pi, unlike acos((tr R - 1) / 2).
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  const double sin_half = q.vec().norm();
  if (sin_half < kSmallAngle) return 2.0 * q.vec() / q.w();
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return angle / sin_half * q.vec();
}

Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  const Eigen::Matrix3d w = skew(theta);
  if (angle < kSmallAngle) return Eigen::Matrix3d::Identity() - 0.5 * w + w * w / 6.0;
  const double a2 = angle * angle;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(angle)) / a2 * w +
         (angle - std::sin(angle)) / (a2 * angle) * w * w;
}

Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  const Eigen::Matrix3d w = skew(theta);
  if (angle < kSmallAngle) return Eigen::Matrix3d::Identity() + 0.5 * w + w * w / 12.0;
  const double a2 = angle * angle, sine = std::sin(angle);
  // At |theta| = pi the (1 + cos) / sin term tends to 0; at 2 pi Jr^-1 is singular (logSO3
  // never returns more than pi). Neither may put an inf into a solver.
  const double coefficient = std::abs(sine) < 1e-9
                                 ? (std::cos(angle) < 0.0 ? 1.0 / a2 : 0.0)
                                 : 1.0 / a2 - (1.0 + std::cos(angle)) / (2.0 * angle * sine);
  return Eigen::Matrix3d::Identity() + 0.5 * w + coefficient * w * w;
}

Pose3 expSE3(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  // V(phi) is the left Jacobian of SO(3), Jl(phi) = Jr(-phi).
  Pose3 out = Pose3::Identity();
  out.linear() = expSO3(phi);
  out.translation() = rightJacobianSO3(-phi) * rho;
  return out;
}

Vector6d logSE3(const Pose3& pose) {
  const Eigen::Vector3d phi = logSO3(pose.linear());
  Vector6d xi;
  xi.head<3>() = rightJacobianInverseSO3(-phi) * pose.translation();
  xi.tail<3>() = phi;
  return xi;
}

Pose3 retract(const Pose3& x, const Vector6d& delta) {
  Pose3 out = Pose3::Identity();
  out.translation() = x.translation() + delta.head<3>();
  out.linear() = x.linear() * expSO3(delta.tail<3>());
  return out;
}

Vector6d localCoordinates(const Pose3& x, const Pose3& y) {
  Vector6d delta;
  delta.head<3>() = y.translation() - x.translation();
  delta.tail<3>() = logSO3(x.linear().transpose() * y.linear());
  return delta;
}

Eigen::RowVector3d yawJacobianRightPerturbation(const Eigen::Matrix3d& r) {
  // R' = R (I + [d]x): dR10 = R11 dz - R12 dy, dR00 = R01 dz - R02 dy, and
  // d atan2(R10, R00) = (R00 dR10 - R10 dR00) / (R00^2 + R10^2).
  const double n = r(0, 0) * r(0, 0) + r(1, 0) * r(1, 0);
  // At pitch +-90 degrees the heading is undefined; so is its derivative (zero, not inf).
  if (n < 1e-12) return Eigen::RowVector3d::Zero();
  Eigen::RowVector3d j;
  j << 0.0, (-r(0, 0) * r(1, 2) + r(1, 0) * r(0, 2)) / n,
      (r(0, 0) * r(1, 1) - r(1, 0) * r(0, 1)) / n;
  return j;
}

Matrix6d conjugatedMotionCovariance(const Pose3& V, const Pose3& motion,
                                    const Matrix6d& covariance) {
  const Eigen::Matrix3d R_V = V.linear();
  const Eigen::Vector3d a = R_V.transpose() * V.translation();
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = R_V;
  J.topRightCorner<3, 3>() = R_V * motion.linear() * skew(a);
  J.bottomRightCorner<3, 3>() = R_V;
  return J * covariance * J.transpose();
}

}  // namespace pidloc
