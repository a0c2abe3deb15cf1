#include "pidloc/pipeline/gravity_estimator.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace pidloc {

GravityEstimator::GravityEstimator(const GravityConfig& config) : config_(config) {
  if (!(config.window_s > 0.0) || !(config.sigma_deg > 0.0) ||
      !(config.max_magnitude_error > 0.0)) {
    throw std::invalid_argument(
        "GravityConfig: window_s, sigma_deg and max_magnitude_error must be > 0");
  }
}

std::optional<GravityReading> GravityEstimator::addFrame(double time,
                                                         const Eigen::Vector3d& specific_force,
                                                         const Pose3& motion, bool motion_valid) {
  const bool usable = motion_valid && specific_force.allFinite() && motion.matrix().allFinite() &&
                      (samples_.empty() || time > samples_.back().time);
  if (!usable) samples_.clear();  // this frame starts the next window
  samples_.push_back({time, specific_force, motion});
  // 1 us of slack: decimal time stamps do not add up exactly.
  if (samples_.size() < 4 || time - samples_.front().time < config_.window_s - 1e-6) {
    return std::nullopt;
  }
  const GravityReading reading = fit();
  // The next window starts at the second-newest frame, so that every accelerometer reading
  // (frames 1..n-2 of a window) is used once.
  samples_.erase(samples_.begin(), samples_.end() - 2);
  return reading;
}

GravityReading GravityEstimator::fit() const {
  const std::size_t n = samples_.size();
  // Poses in the newest frame's coordinates, walking back: T_{k-1} = T_k M_k^-1.
  std::vector<Eigen::Matrix3d> rotation(n);
  std::vector<Eigen::Vector3d> position(n);
  rotation[n - 1].setIdentity();
  position[n - 1].setZero();
  for (std::size_t k = n - 1; k >= 1; --k) {
    rotation[k - 1] = rotation[k] * samples_[k].motion.linear().transpose();
    position[k - 1] = position[k] - rotation[k - 1] * samples_[k].motion.translation();
  }
  // Double integration of C_k f_k (S) and of a unit input (G), both zero at frames 0 and 1.
  Eigen::Vector3d s = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  double g = 0.0, gv = 0.0;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();  // A^T A, A rows [1, tau, -G]
  Eigen::Matrix3d rhs = Eigen::Matrix3d::Zero();     // A^T (P - S), one column per axis
  for (std::size_t k = 0; k < n; ++k) {
    if (k >= 2) {
      const double w = 0.5 * (samples_[k].time - samples_[k - 2].time);  // of frame k-1
      const double h = samples_[k].time - samples_[k - 1].time;
      v += rotation[k - 1] * samples_[k - 1].specific_force * w;
      gv += w;
      s += v * h;
      g += gv * h;
    }
    const Eigen::Vector3d row(1.0, samples_[k].time - samples_[0].time, -g);
    normal += row * row.transpose();
    rhs += row * (position[k] - s).transpose();
  }
  const Eigen::Matrix3d solution = normal.ldlt().solve(rhs);  // rows p_0, v_0, gamma
  const Eigen::Vector3d gamma = solution.row(2).transpose();
  GravityReading out;
  out.magnitude = gamma.norm();
  out.up = gamma.normalized();
  out.accepted = gamma.allFinite() &&
                 std::abs(out.magnitude - kStandardGravity) <= config_.max_magnitude_error;
  return out;
}

}  // namespace pidloc
