#pragma once
// g2o's error coordinates against pidloc's, shared by g2o_writer.h and g2o_reader.h (the
// derivation is in g2o_writer.h). With e pidloc's error and e_g2o g2o's, e = B e_g2o to first
// order, so information goes out as B^T Sigma^-1 B and comes back as Sigma = B I^-1 B^T.

#include <Eigen/Geometry>

#include "pidloc/geometry/lie.h"

namespace pidloc {

// A 6-DoF edge measured with rotation R_m: B = diag(R_m, 2 I).
inline Matrix6d pidlocFromG2oError(const Eigen::Matrix3d& measured_rotation) {
  Matrix6d b = Matrix6d::Zero();
  b.block<3, 3>(0, 0) = measured_rotation;
  b.block<3, 3>(3, 3) = 2.0 * Eigen::Matrix3d::Identity();
  return b;
}

// An x-y-yaw fix written as a prior at Rz(yaw_m): B3 = diag(R2(yaw_m), 2) on g2o's (x, y, qz).
inline Eigen::Matrix3d planarPidlocFromG2oError(double measured_yaw) {
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  b.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(measured_yaw).toRotationMatrix();
  b(2, 2) = 2.0;
  return b;
}

// The axes of g2o's 6-vector error (translation, quaternion vector) that a fix informs.
inline constexpr int kPlanarG2oAxes[3] = {0, 1, 5};  // x, y, qz

}  // namespace pidloc
