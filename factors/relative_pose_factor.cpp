#include "pidloc/factors/relative_pose_factor.h"

#include <stdexcept>
#include <string>

namespace pidloc {

RelativePoseFactor::RelativePoseFactor(const Pose3& measured, const RobustNoise<6>& noise)
    : measured_(measured), noise_(noise) {
  validatePose(measured, "RelativePoseFactor measurement");
}

RelativePoseFactor::RelativePoseFactor(const Pose3& measured, const Matrix6d& covariance)
    : RelativePoseFactor(measured, GaussianNoise6::fromCovariance(covariance)) {}

Vector6d RelativePoseFactor::error(const Pose3& a, const Pose3& b, Jacobian* H_a,
                                   Jacobian* H_b) const {
  const Eigen::Matrix3d r_a_t = a.linear().transpose();
  const Eigen::Vector3d t_ab = r_a_t * (b.translation() - a.translation());
  const Eigen::Matrix3d r_ab = r_a_t * b.linear();
  Vector6d e;
  e.head<3>() = t_ab - measured_.translation();
  e.tail<3>() = logSO3(measured_.linear().transpose() * r_ab);
  if (H_a || H_b) {
    const Eigen::Matrix3d jr_inv = rightJacobianInverseSO3(e.tail<3>());
    if (H_a) {
      H_a->setZero();
      H_a->block<3, 3>(0, 0) = -r_a_t;
      H_a->block<3, 3>(0, 3) = skew(t_ab);
      H_a->block<3, 3>(3, 3) = -jr_inv * r_ab.transpose();
    }
    if (H_b) {
      H_b->setZero();
      H_b->block<3, 3>(0, 0) = r_a_t;
      H_b->block<3, 3>(3, 3) = jr_inv;
    }
  }
  return e;
}

Eigen::VectorXd RelativePoseFactor::evaluateError(const Pose3& a, const Pose3& b,
                                                  Eigen::MatrixXd* H_a,
                                                  Eigen::MatrixXd* H_b) const {
  Jacobian j_a, j_b;
  const Vector6d e = error(a, b, H_a ? &j_a : nullptr, H_b ? &j_b : nullptr);
  if (H_a) *H_a = j_a;
  if (H_b) *H_b = j_b;
  return e;
}

bool RelativePoseFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Pose3 a = poseFromParameters(parameters[0]);
  const Pose3 b = poseFromParameters(parameters[1]);
  const bool want_a = jacobians != nullptr && jacobians[0] != nullptr;
  const bool want_b = jacobians != nullptr && jacobians[1] != nullptr;
  Jacobian h_a, h_b;
  const Vector6d e = error(a, b, want_a ? &h_a : nullptr, want_b ? &h_b : nullptr);
  const Matrix6d& s = noise_.gaussian().sqrtInformation();
  Eigen::Map<Vector6d>{residuals} = s * e;
  if (want_a) ambientJacobian<6>(parameters[0], Jacobian(s * h_a), jacobians[0]);
  if (want_b) ambientJacobian<6>(parameters[1], Jacobian(s * h_b), jacobians[1]);
  return true;
}

}  // namespace pidloc
