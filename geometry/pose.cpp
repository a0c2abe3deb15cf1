#include "pidloc/geometry/pose.h"

#include <Eigen/SVD>
#include <cmath>

namespace pidloc {

double wrapAngle(double angle) {
  double wrapped = std::remainder(angle, 2.0 * M_PI);  // in [-pi, pi]
  if (wrapped <= -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

double yawOf(const Eigen::Matrix3d& rotation) {
  return std::atan2(rotation(1, 0), rotation(0, 0));
}

Eigen::Matrix3d rotationFromRollPitchYaw(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rollPitchYawOf(const Eigen::Matrix3d& r) {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  return {roll, pitch, yaw};
}

Eigen::Vector3d upInBody(const Eigen::Matrix3d& rotation) {
  return rotation.transpose() * Eigen::Vector3d::UnitZ();
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Pose2 toPose2(const Pose3& pose) {
  return {pose.translation().x(), pose.translation().y(), yawOf(pose.linear())};
}

Pose3 toPose3(const Pose2& pose, double z) {
  Pose3 out = Pose3::Identity();
  out.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.translation() = Eigen::Vector3d(pose.x, pose.y, z);
  return out;
}

Eigen::Vector2d transformPoint(const Pose2& pose, const Eigen::Vector2d& p) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y()};
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const Eigen::Vector2d t = transformPoint(a, b.translation());
  return {t.x(), t.y(), wrapAngle(a.yaw + b.yaw)};
}

Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, wrapAngle(-a.yaw)};
}

Pose2 between(const Pose2& a, const Pose2& b) {
  return compose(inverse(a), b);
}

void composeJacobians(const Pose2& a, const Pose2& b, Eigen::Matrix3d* d_a, Eigen::Matrix3d* d_b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  if (d_a) {
    // x_c = x_a + c x_b - s y_b, y_c = y_a + s x_b + c y_b, yaw_c = yaw_a + yaw_b.
    *d_a << 1, 0, -s * b.x - c * b.y,  //
        0, 1, c * b.x - s * b.y,       //
        0, 0, 1;
  }
  if (d_b) {
    *d_b << c, -s, 0,  //
        s, c, 0,       //
        0, 0, 1;
  }
}

Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

bool isRotation(const Eigen::Matrix3d& m, double tolerance) {
  if (!m.allFinite()) return false;
  return (m.transpose() * m - Eigen::Matrix3d::Identity()).norm() < tolerance &&
         std::abs(m.determinant() - 1.0) < tolerance;
}

}  // namespace pidloc
