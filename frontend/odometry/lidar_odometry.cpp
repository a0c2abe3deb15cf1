#include "pidloc/frontend/odometry/lidar_odometry.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "pidloc/frontend/odometry/deskew.h"
#include "pidloc/frontend/odometry/preprocessing.h"

namespace pidloc::odometry {
namespace {

constexpr double kDegree = M_PI / 180.0;

// The motion `scale` times as long under constant velocity: geodesic on SE(3).
Pose3 scaleMotion(const Pose3& motion, double scale) {
  if (scale == 1.0) return motion;
  return expSE3(scale * logSE3(motion));
}

Matrix6d diagonalCovariance(double sigma_translation, double sigma_rotation) {
  Vector6d variances;
  variances << Eigen::Vector3d::Constant(sigma_translation * sigma_translation),
      Eigen::Vector3d::Constant(sigma_rotation * sigma_rotation);
  return variances.asDiagonal();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("odometry configuration: " + what);
}

}  // namespace

void validate(const LidarOdometryConfig& c) {
  require(c.max_range > 0.0, "max_range must be positive");
  require(c.min_range >= 0.0 && c.min_range < c.max_range, "need 0 <= min_range < max_range");
  require(c.voxel_size > 0.0, "voxel_size must be positive");
  require(c.max_points_per_voxel >= 1, "max_points_per_voxel must be at least 1");
  require(c.scan_period > 0.0, "scan_period must be positive");
  require(c.initial_threshold > 0.0, "initial_threshold must be positive");
  require(c.min_motion >= 0.0, "min_motion must not be negative");
  require(c.registration.max_iterations >= 1, "max_iterations must be at least 1");
  require(c.registration.convergence_threshold > 0.0, "convergence_threshold must be positive");
  require(c.registration.max_threads >= 0, "max_threads must not be negative");
  require(c.min_points >= 3, "min_points must be at least 3");
  require(c.min_correspondences >= 3, "min_correspondences must be at least 3");
  require(c.degenerate_ratio >= 0.0 && c.degenerate_ratio < 1.0, "need 0 <= degenerate_ratio < 1");
  require(c.max_consecutive_failures >= 1, "max_consecutive_failures must be at least 1");
  require(c.floor_sigma_translation > 0.0 && c.floor_sigma_rotation_deg > 0.0,
          "the covariance floor must be positive");
  require(c.failed_sigma_translation > 0.0 && c.failed_sigma_rotation_deg > 0.0,
          "the failed-frame sigmas must be positive");
}

LidarOdometry::LidarOdometry(const LidarOdometryConfig& config)
    : config_((validate(config), config)),
      map_(config.voxel_size, config.max_range, config.max_points_per_voxel),
      threshold_(config.initial_threshold, config.min_motion, config.max_range),
      registration_(config.registration) {}

OdometryFrame LidarOdometry::registerFrame(const PointCloud& scan, std::optional<double> time) {
  std::vector<Eigen::Vector3d> points(scan.points.size());
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = scan.points[i].cast<double>();
  return registerFrame(std::move(points), {}, time);
}

void LidarOdometry::setInitialMotion(const Pose3& motion, double interval) {
  if (!(interval > 0.0) || !motion.matrix().allFinite()) {
    throw std::invalid_argument(
        "LidarOdometry::setInitialMotion: a finite motion over a positive "
        "interval");
  }
  last_motion_ = motion;
  last_dt_ = interval;
  has_velocity_ = true;
}

double LidarOdometry::intervalRatio(std::optional<double> time) const {
  if (!time || !last_time_ || last_dt_ <= 0.0) return 1.0;
  const double dt = *time - *last_time_;
  return dt > 0.0 ? dt / last_dt_ : 1.0;
}

OdometryFrame LidarOdometry::registerFrame(std::vector<Eigen::Vector3d> points,
                                           std::vector<double> timestamps,
                                           std::optional<double> time) {
  // Checked before any state changes: timestamps for some other scan are a caller's bug.
  if (!timestamps.empty() && timestamps.size() != points.size()) {
    throw std::invalid_argument(
        "LidarOdometry::registerFrame: " + std::to_string(timestamps.size()) + " timestamps for " +
        std::to_string(points.size()) + " points (give one per point, or none for azimuth times)");
  }
  OdometryFrame frame;
  frame.index = frames_++;
  frame.input_points = points.size();
  // The very first scan defines the odometry frame: it is not moved by a seeded velocity.
  const bool first_scan = !map_started_ && frames_ == 1;
  const Pose3 predicted_motion = scaleMotion(last_motion_, intervalRatio(time));
  const Pose3 prediction = first_scan ? last_pose_ : last_pose_ * predicted_motion;

  cropRange(&points, &timestamps, config_.min_range, config_.max_range);
  frame.cropped_points = points.size();
  if (config_.deskew && has_velocity_ && !points.empty()) {
    if (timestamps.size() != points.size()) timestamps = azimuthTimestamps(points);
    const double sweep = last_dt_ > 0.0 ? config_.scan_period / last_dt_ : 1.0;
    deskew(&points, timestamps, scaleMotion(last_motion_, sweep));
  }
  // The map takes the finer sampling (denser targets, better matches); ICP the coarser one
  // (fewer, spatially even residuals: the near ground no longer outvotes everything else).
  const std::vector<Eigen::Vector3d> map_points = voxelDownsample(points, 0.5 * config_.voxel_size);
  const std::vector<Eigen::Vector3d> source = voxelDownsample(map_points, 1.5 * config_.voxel_size);
  frame.source_points = source.size();

  auto finish = [&](const Pose3& pose) {
    if (time && last_time_ && *time > *last_time_) last_dt_ = *time - *last_time_;
    if (time) last_time_ = time;
    last_motion_ = last_pose_.inverse() * pose;
    last_pose_ = pose;
    frame.pose = pose;
    frame.motion = last_motion_;
  };

  if (source.size() < config_.min_points) {
    fail(&frame, std::to_string(source.size()) + " points after preprocessing (need " +
                     std::to_string(config_.min_points) + ")");
    finish(prediction);
    return frame;
  }

  if (map_.empty()) {
    // Nothing to register against: the scan starts the map where the prediction puts it.
    map_.update(map_points, prediction);
    frame.flags |= kOdometryInitial;
    frame.reason = map_started_ ? "map restarted" : "first scan";
    // After a restart the motion is only the constant-velocity guess: say so, with the failed
    // frames' covariance, so that a back end does not trust it.
    const bool restarted = map_started_;
    map_started_ = true;
    if (restarted) frame.flags |= kOdometryFailed;
    frame.covariance = restarted ? diagonalCovariance(config_.failed_sigma_translation,
                                                      config_.failed_sigma_rotation_deg * kDegree)
                                 : diagonalCovariance(config_.floor_sigma_translation,
                                                      config_.floor_sigma_rotation_deg * kDegree);
    frame.sigma = config_.initial_threshold;
    consecutive_failures_ = 0;
    const Pose3 seeded_motion = last_motion_;
    finish(prediction);
    if (first_scan && has_velocity_) last_motion_ = seeded_motion;  // keep setInitialMotion's
    return frame;
  }

  frame.sigma = has_moved_ ? threshold_.sigma() : config_.initial_threshold;
  const RegistrationResult result =
      registration_.align(source, map_, prediction, 3.0 * frame.sigma, frame.sigma / 3.0);
  frame.correspondences = result.correspondences;
  frame.iterations = result.iterations;
  const double dof = 3.0 * result.weight_sum - 6.0;

  if (result.correspondences < config_.min_correspondences || dof <= 0.0) {
    fail(&frame, std::to_string(result.correspondences) + " correspondences (need " +
                     std::to_string(config_.min_correspondences) + ")");
    finish(prediction);
    return frame;
  }
  if (!result.converged) {
    fail(&frame, "ICP did not converge in " + std::to_string(result.iterations) + " iterations");
    finish(prediction);
    return frame;
  }
  double sum_range2 = 0.0;
  for (const Eigen::Vector3d& p : source) sum_range2 += p.squaredNorm();
  const double rms_range = std::sqrt(sum_range2 / source.size());
  frame.residual_rms = std::sqrt(result.weighted_sse / (3.0 * result.weight_sum));
  const Matrix6d covariance = motionCovariance(result, rms_range, &frame.condition);
  if (!covariance.allFinite()) {
    fail(&frame, "singular ICP information");
    finish(prediction);
    return frame;
  }
  frame.covariance = covariance;
  if (frame.condition < config_.degenerate_ratio) {
    frame.flags |= kOdometryDegenerate;
    frame.reason = "ICP information condition " + std::to_string(frame.condition);
  }
  consecutive_failures_ = 0;
  threshold_.update(prediction.inverse() * result.pose);
  map_.update(map_points, result.pose);
  finish(result.pose);
  has_velocity_ = true;
  // As KISS-ICP: keep the generous initial gate until the vehicle has really left the start.
  if (!has_moved_) has_moved_ = last_pose_.translation().norm() > 5.0 * config_.min_motion;
  return frame;
}

void LidarOdometry::fail(OdometryFrame* frame, std::string reason) {
  frame->flags |= kOdometryFailed;
  frame->reason = std::move(reason);
  frame->covariance = diagonalCovariance(config_.failed_sigma_translation,
                                         config_.failed_sigma_rotation_deg * kDegree);
  // A map that keeps failing is more likely wrong than the scans: start over from the next one.
  if (++consecutive_failures_ >= config_.max_consecutive_failures) {
    map_.clear();
    consecutive_failures_ = 0;
  }
}

// The covariance of the relative motion from the ICP normal equations.
//
// Near the solution the weighted cost is sum_i w_i |r_i + J_i delta|^2, so with residuals of
// variance s^2 per axis the estimate's covariance is s^2 H^-1 (H = sum_i w_i J_i^T J_i). s^2 is
// estimated from the fit itself: the weighted residual sum over the effective degrees of
// freedom, 3 sum_i w_i - 6 (3 residual components per correspondence, weights counting how
// much of each correspondence the kernel kept, 6 parameters estimated). This treats the map as
// exact, i.e. it is the uncertainty of the pose relative to the map, which was built from the
// previous poses: so it is read as the uncertainty of the motion since the previous scan.
//
// H is in the tangent space of the absolute pose x = x_prev * m. With x_prev fixed,
// m [+] (e_p, e_theta) = (t_m + e_p, R_m Exp(e_theta)) gives
// x = (t_prev + R_prev t_m + R_prev e_p, R_prev R_m Exp(e_theta)), so d_p = R_prev e_p and
// d_theta = e_theta: Sigma_m = A Sigma_x A^T with A = diag(R_prev^T, I).
//
// The floor (floor_sigma_*) is then added, see LidarOdometryConfig.
Matrix6d LidarOdometry::motionCovariance(const RegistrationResult& result, double rms_range,
                                         double* condition) const {
  const double variance = result.weighted_sse / (3.0 * result.weight_sum - 6.0);
  // Rotations as arc length at the scan's RMS range: both blocks in metres, so that the
  // eigenvalue ratio compares like with like and the inverse is well scaled.
  Vector6d scale;
  scale << 1.0, 1.0, 1.0, Eigen::Vector3d::Constant(1.0 / std::max(rms_range, 1.0));
  const Matrix6d scaled = scale.asDiagonal() * result.hessian * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(scaled);
  const Vector6d lambda = eigen.eigenvalues();
  if (eigen.info() != Eigen::Success || !(lambda(0) > 0.0)) {
    *condition = 0.0;
    return Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  *condition = lambda(0) / lambda(5);
  const Matrix6d scaled_inverse =
      eigen.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  const Matrix6d pose_covariance =
      variance * scale.asDiagonal() * scaled_inverse * scale.asDiagonal();
  Matrix6d A = Matrix6d::Identity();
  A.topLeftCorner<3, 3>() = last_pose_.linear().transpose();
  Matrix6d covariance = A * pose_covariance * A.transpose();
  covariance += diagonalCovariance(config_.floor_sigma_translation,
                                   config_.floor_sigma_rotation_deg * kDegree);
  return 0.5 * (covariance + covariance.transpose());
}

}  // namespace pidloc::odometry
