#pragma once
// How a 6-DoF pose lives in a Ceres parameter block, and the manifold that moves it.
//
// Layout: one block of 7 doubles [px py pz qx qy qz qw] (translation in the map frame, then the
// unit quaternion in Eigen's coefficient order). The manifold's tangent is geometry/lie.h's
//
//   x [+] d = ( p + d_p ,  R Exp(d_theta) ),   d = (d_p, d_theta),
//
// a full-angle rotation vector on the right. (Ceres' own EigenQuaternionManifold uses the
// half-angle, so its tangent covariances would be 4x off against every pidloc covariance.)
//
// Cost functions here compute their Jacobian J_t in this tangent and hand Ceres the ambient
// Jacobian J_t * MinusJacobian(x): MinusJacobian(x) * PlusJacobian(x) = I, so Ceres recovers
// exactly J_t when it multiplies by PlusJacobian (see ambientJacobian below).

#include <ceres/manifold.h>

#include <Eigen/Core>

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

constexpr int kPoseAmbientSize = 7;
constexpr int kPoseTangentSize = 6;

// Block <-> pose. poseFromParameters normalizes the quaternion.
Pose3 poseFromParameters(const double* x);
void poseToParameters(const Pose3& pose, double* x);
// Throw std::invalid_argument naming `what` unless `pose` is finite with a proper rotation.
void validatePose(const Pose3& pose, const char* what);

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseAmbientSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  // d Plus(x, delta) / d delta at delta = 0, 7x6 row-major.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  // y [-] x = (p_y - p_x, Log(R_x^T R_y)), the inverse of Plus (lie.h localCoordinates).
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  // d Minus(y, x) / d y at y = x, 6x7 row-major.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

using PoseAmbientMatrix =
    Eigen::Matrix<double, kPoseAmbientSize, kPoseTangentSize, Eigen::RowMajor>;
using PoseLiftMatrix = Eigen::Matrix<double, kPoseTangentSize, kPoseAmbientSize, Eigen::RowMajor>;

PoseAmbientMatrix posePlusJacobian(const double* x);
PoseLiftMatrix poseMinusJacobian(const double* x);

// Writes J_tangent (rows x 6) as the row-major ambient Jacobian (rows x 7) Ceres expects.
template <int Rows>
void ambientJacobian(const double* x, const Eigen::Matrix<double, Rows, kPoseTangentSize>& tangent,
                     double* ambient) {
  Eigen::Map<Eigen::Matrix<double, Rows, kPoseAmbientSize, Eigen::RowMajor>>{ambient} =
      tangent * poseMinusJacobian(x);
}

}  // namespace pidloc
