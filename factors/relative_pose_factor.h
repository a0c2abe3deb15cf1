#pragma once
// RelativePoseFactor: an SE(3) "between" measurement, e.g. LiDAR odometry from pose a to pose b.
//
// Measured: T_m ~ T_ab = T_a^-1 T_b, with a 6x6 covariance Sigma of the error below.
// Estimate: t_ab = R_a^T (t_b - t_a),  R_ab = R_a^T R_b.
// Error:    e = localCoordinates(T_m, T_ab) = [ t_ab - t_m ;  Log(R_m^T R_ab) ]
//           -- the same (d_p, d_theta) tangent as geometry/lie.h, written in frame a, so the
//           odometry covariance lives in the convention every pidloc covariance uses.
// Residual: r = S e, S^T S = Sigma^-1.
// Jacobians in the tangent x [+] d = (p + d_p, R Exp(d_theta)), with e_theta = Log(R_m^T R_ab)
// and Jr^-1 the inverse right Jacobian of SO(3):
//   de_p/dd_p_a = -R_a^T         de_p/dd_theta_a = [t_ab]x
//   de_theta/dd_p_a = 0          de_theta/dd_theta_a = -Jr^-1(e_theta) R_ab^T
//   de_p/dd_p_b = R_a^T          de_p/dd_theta_b = 0
//   de_theta/dd_p_b = 0          de_theta/dd_theta_b = Jr^-1(e_theta)
// (From (R_a Exp(w))^T (t_b - t_a) ~= t_ab + [t_ab]x w and
//  R_m^T Exp(-w) R_ab = R_m^T R_ab Exp(-R_ab^T w).)

#include <ceres/sized_cost_function.h>

#include "pidloc/factors/pose_manifold.h"
#include "pidloc/factors/robust_noise.h"

namespace pidloc {

class RelativePoseFactor final
    : public ceres::SizedCostFunction<6, kPoseAmbientSize, kPoseAmbientSize> {
 public:
  using Jacobian = Eigen::Matrix<double, 6, kPoseTangentSize>;

  // Throws std::invalid_argument for a non-finite measurement or a matrix that is not a rotation.
  RelativePoseFactor(const Pose3& measured, const RobustNoise<6>& noise);
  RelativePoseFactor(const Pose3& measured, const Matrix6d& covariance);

  const Pose3& measured() const { return measured_; }
  const RobustNoise<6>& noiseModel() const { return noise_; }

  Vector6d error(const Pose3& a, const Pose3& b, Jacobian* H_a = nullptr,
                 Jacobian* H_b = nullptr) const;
  Eigen::VectorXd evaluateError(const Pose3& a, const Pose3& b, Eigen::MatrixXd* H_a = nullptr,
                                Eigen::MatrixXd* H_b = nullptr) const;

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Pose3 measured_;
  RobustNoise<6> noise_;
};

}  // namespace pidloc
