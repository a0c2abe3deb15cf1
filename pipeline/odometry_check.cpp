#include "pidloc/pipeline/odometry_check.h"

#include <stdexcept>

#include "pidloc/factors/chi_square.h"
#include "pidloc/pipeline/gravity_estimator.h"

namespace pidloc {

OdometryCheck::OdometryCheck(const OdometryCheckConfig& config) : config_(config) {
  if (!(config.acceleration_sigma > 0.0) || !(config.initial_velocity_sigma > 0.0)) {
    throw std::invalid_argument("OdometryCheck: sigmas must be > 0");
  }
  if (config.max_rejections_in_row < 1) {
    throw std::invalid_argument("OdometryCheck: max_rejections_in_row must be >= 1");
  }
  if (!(config.gate_confidence > 0.0 && config.gate_confidence < 1.0)) {
    throw std::invalid_argument("OdometryCheck: gate_confidence must be in (0, 1)");
  }
  gate_ = chiSquareQuantile(3, config.gate_confidence);
}

void OdometryCheck::setInitialVelocity(const Eigen::Vector3d& velocity) {
  velocity_ = velocity;
  velocity_covariance_ =
      Eigen::Matrix3d::Identity() * config_.initial_velocity_sigma * config_.initial_velocity_sigma;
}

OdometryCheckResult OdometryCheck::check(const Pose3& motion, const Matrix6d& covariance, double dt,
                                         const Eigen::Vector3d& previous_force,
                                         const Eigen::Vector3d& force, const Eigen::Vector3d& up,
                                         bool measured) {
  OdometryCheckResult result;
  result.motion = motion;
  result.covariance = covariance;
  if (!(dt > 0.0)) return result;  // nothing to predict over (a repeated timestamp)
  const Eigen::Matrix3d& R = motion.linear();
  const Eigen::Vector3d mean_acceleration =
      0.5 * (previous_force + R * force) - GravityEstimator::kStandardGravity * up;
  const Eigen::Matrix3d half_interval_noise =
      Eigen::Matrix3d::Identity() * std::pow(config_.acceleration_sigma * 0.5 * dt, 2);

  Eigen::Vector3d mean_velocity = velocity_ + mean_acceleration * 0.5 * dt;
  Eigen::Matrix3d mean_covariance = velocity_covariance_ + half_interval_noise;
  result.predicted_velocity = mean_velocity;
  if (measured) {
    result.checked = true;
    result.odometry_velocity = motion.translation() / dt;
    const Eigen::Matrix3d W = covariance.topLeftCorner<3, 3>() / (dt * dt);
    const Eigen::Vector3d nu = result.odometry_velocity - mean_velocity;
    const Eigen::Matrix3d S = mean_covariance + W;
    const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
    result.nis = nu.dot(S_ldlt.solve(nu));
    result.consistent = result.nis <= gate_;
    rejections_in_row_ = result.consistent ? 0 : rejections_in_row_ + 1;
    if (rejections_in_row_ >= config_.max_rejections_in_row) {
      // Too many in a row: the filter is the one that is wrong. Restart from the odometry.
      rejections_in_row_ = 0;
      result.consistent = true;
      result.restarted = true;
      mean_velocity = result.odometry_velocity;
      mean_covariance = W;
    } else if (result.consistent) {
      const Eigen::Matrix3d K = S_ldlt.solve(mean_covariance).transpose();  // P_m S^-1
      mean_velocity += K * nu;
      mean_covariance = (Eigen::Matrix3d::Identity() - K) * mean_covariance;
      mean_covariance = 0.5 * (mean_covariance + mean_covariance.transpose());
    } else {
      result.motion.translation() = mean_velocity * dt;
      result.covariance.topLeftCorner<3, 3>() = mean_covariance * dt * dt;
      result.covariance.topRightCorner<3, 3>().setZero();
      result.covariance.bottomLeftCorner<3, 3>().setZero();
    }
  }
  velocity_ = R.transpose() * (mean_velocity + mean_acceleration * 0.5 * dt);
  velocity_covariance_ = R.transpose() * (mean_covariance + half_interval_noise) * R;
  return result;
}

}  // namespace pidloc
