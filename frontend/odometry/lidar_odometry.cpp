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

// The floor added to every registered frame's covariance: translation, roll and pitch (about the
// LiDAR's x and y axes), heading (about its up axis, z).
Matrix6d floorCovariance(const LidarOdometryConfig& c) {
  Vector6d sigma;
  const double tilt = c.floor_sigma_rotation_deg * kDegree;
  sigma << Eigen::Vector3d::Constant(c.floor_sigma_translation), tilt, tilt,
      c.floor_sigma_yaw_deg * kDegree;
  return sigma.cwiseAbs2().asDiagonal();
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
  require(c.plane_sigma_scale > 0.0, "plane_sigma_scale must be positive");
  require(c.prediction_sigma_translation > 0.0 && c.prediction_sigma_rotation_deg > 0.0,
          "the prediction sigmas must be positive");
  require(c.floor_sigma_translation > 0.0 && c.floor_sigma_rotation_deg > 0.0 &&
              c.floor_sigma_yaw_deg > 0.0,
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

void LidarOdometry::restart() {
  map_.clear();
  last_motion_ = Pose3::Identity();
  last_time_.reset();  // the gap is no interval of the constant-velocity model
  has_velocity_ = false;
  consecutive_failures_ = 0;
}

double LidarOdometry::intervalRatio(std::optional<double> time) const {
  if (!time || !last_time_ || last_dt_ <= 0.0) return 1.0;
  const double dt = *time - *last_time_;
  return dt > 0.0 ? dt / last_dt_ : 1.0;
}

// As KISS-ICP's RegisterFrame: predict, preprocess, register, then keep the books.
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
  const Prediction predicted = predict(time, frame.index);
  const Scan scan = preprocess(std::move(points), std::move(timestamps), &frame);
  Pose3 pose = predicted.pose;
  bool keep_seeded_motion = false;
  std::optional<Pose3> registered;
  if (scan.source.size() < config_.min_points) {
    fail(&frame, std::to_string(scan.source.size()) + " points after preprocessing (need " +
                     std::to_string(config_.min_points) + ")");
  } else if (map_.empty()) {
    startMap(scan, predicted, &frame);
    keep_seeded_motion = predicted.first_scan && has_velocity_;
  } else if ((registered = registerScan(scan, predicted, &frame))) {
    pose = *registered;
  }
  finish(pose, time, keep_seeded_motion, &frame);
  if (registered) {
    has_velocity_ = true;
    // As KISS-ICP: keep the generous initial gate until the vehicle has really left the start.
    if (!has_moved_) has_moved_ = last_pose_.translation().norm() > 5.0 * config_.min_motion;
  }
  return frame;
}

LidarOdometry::Prediction LidarOdometry::predict(std::optional<double> time,
                                                 std::size_t index) const {
  Prediction p;
  // The very first scan defines the odometry frame: it is not moved by a seeded velocity.
  p.first_scan = !map_started_ && index == 0;
  p.interval_ratio = intervalRatio(time);
  p.pose = p.first_scan ? last_pose_ : last_pose_ * scaleMotion(last_motion_, p.interval_ratio);
  return p;
}

LidarOdometry::Scan LidarOdometry::preprocess(std::vector<Eigen::Vector3d> points,
                                              std::vector<double> timestamps,
                                              OdometryFrame* frame) const {
  cropRange(&points, &timestamps, config_.min_range, config_.max_range);
  frame->cropped_points = points.size();
  if (config_.deskew && has_velocity_ && !points.empty()) {
    if (timestamps.size() != points.size()) timestamps = azimuthTimestamps(points);
    const double sweep = last_dt_ > 0.0 ? config_.scan_period / last_dt_ : 1.0;
    deskew(&points, timestamps, scaleMotion(last_motion_, sweep));
  }
  // The map takes the finer sampling (denser targets, better matches); ICP the coarser one
  // (fewer, spatially even residuals: the near ground no longer outvotes everything else).
  Scan scan;
  scan.map_points = voxelDownsample(points, 0.5 * config_.voxel_size);
  scan.source = voxelDownsample(scan.map_points, 1.5 * config_.voxel_size);
  frame->source_points = scan.source.size();
  return scan;
}

void LidarOdometry::startMap(const Scan& scan, const Prediction& predicted, OdometryFrame* frame) {
  // Nothing to register against: the scan starts the map where the prediction puts it.
  map_.update(scan.map_points, predicted.pose);
  frame->flags |= kOdometryInitial;
  frame->reason = map_started_ ? "map restarted" : "first scan";
  // After a restart the motion is only the constant-velocity guess: say so, with the failed
  // frames' covariance, so that a back end does not trust it.
  const bool restarted = map_started_;
  map_started_ = true;
  if (restarted) frame->flags |= kOdometryFailed;
  frame->covariance = restarted ? diagonalCovariance(config_.failed_sigma_translation,
                                                     config_.failed_sigma_rotation_deg * kDegree)
                                : floorCovariance(config_);
  frame->sigma = config_.initial_threshold;
  consecutive_failures_ = 0;
}

std::optional<Pose3> LidarOdometry::registerScan(const Scan& scan, const Prediction& predicted,
                                                 OdometryFrame* frame) {
  frame->sigma = has_moved_ ? threshold_.sigma() : config_.initial_threshold;
  const RegistrationResult result = registration_.align(scan.source, map_, predicted.pose,
                                                        3.0 * frame->sigma, frame->sigma / 3.0);
  frame->correspondences = result.correspondences;
  frame->iterations = result.iterations;
  const double dof = 3.0 * result.weight_sum - 6.0;
  if (result.correspondences < config_.min_correspondences || dof <= 0.0) {
    fail(frame, std::to_string(result.correspondences) + " correspondences (need " +
                    std::to_string(config_.min_correspondences) + ")");
    return std::nullopt;
  }
  if (!result.converged) {
    fail(frame, "ICP did not converge in " + std::to_string(result.iterations) + " iterations");
    return std::nullopt;
  }
  double sum_range2 = 0.0;
  for (const Eigen::Vector3d& p : scan.source) sum_range2 += p.squaredNorm();
  const double rms_range = std::sqrt(sum_range2 / scan.source.size());
  frame->residual_rms = std::sqrt(result.weighted_sse / (3.0 * result.weight_sum));
  const PlaneInformation planes =
      planeInformation(scan.source, map_, result.pose, 1.5 * config_.voxel_size, 3.0 * frame->sigma,
                       0.1, config_.registration.max_threads != 1);
  frame->planes = planes.planes;
  const Refined refined = refine(result.pose, planes, predicted.pose, predicted.interval_ratio,
                                 rms_range, &frame->condition);
  if (!refined.covariance.allFinite()) {
    fail(frame, "singular ICP information");
    return std::nullopt;
  }
  frame->covariance = refined.covariance;
  if (frame->condition < config_.degenerate_ratio) {
    frame->flags |= kOdometryDegenerate;
    frame->reason = "plane information condition " + std::to_string(frame->condition);
  }
  consecutive_failures_ = 0;
  threshold_.update(predicted.pose.inverse() * refined.pose);
  map_.update(scan.map_points, refined.pose);
  return refined.pose;
}

void LidarOdometry::finish(const Pose3& pose, std::optional<double> time, bool keep_seeded_motion,
                           OdometryFrame* frame) {
  if (time && last_time_ && *time > *last_time_) last_dt_ = *time - *last_time_;
  if (time) last_time_ = time;
  frame->motion = last_pose_.inverse() * pose;
  // The first scan keeps the velocity setInitialMotion seeded for the next prediction.
  if (!keep_seeded_motion) last_motion_ = frame->motion;
  last_pose_ = pose;
  frame->pose = pose;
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

// The registered pose and its covariance, from the scan's point-to-plane information
// (localizability.h) and the constant-velocity prediction.
//
// Near the registered pose x_r the point-to-plane cost is sum_i (r_i + J_i d)^2; with residuals
// of variance s^2 along the normals the scan's information is I_s = H / s^2, H = sum J_i^T J_i.
// s^2 is estimated from the fit itself (sum r_i^2 over planes - 6). That would hold for
// independent residuals, but neighbouring points sample the same surfaces and share the voxel
// discretisation, so s is scaled by kappa = plane_sigma_scale, measured on calibration drives.
//
// Point-to-point ICP also "measures" directions that no surface constrains (the rings move with
// the sensor; localizability.h), and there it settles near whatever it started from. Those
// directions are remapped (Zhang, Kaess and Singh, ICRA 2016): an eigenvector v of I_s is weak
// when the scan knows it less than remap_information_ratio times better than the prediction x_p
// does, v^T I_s v < ratio v^T I_p v, with I_p = diag(I / sigma_t^2, I / sigma_r^2)
// (prediction_sigma_*: how far a car departs from constant velocity in one frame). Along the
// weak directions the pose takes one Gauss-Newton step from x_r of the point-to-plane cost
// plus the prediction,
//   sum_i (r_i + J_i d)^2 / s^2 + |x_r [+] d [-] x_p|^2_{I_p},   g = sum_i J_i^T r_i / s^2:
//   d = P_weak (I_s + I_p)^-1 (I_p (x_p [-] x_r) - g),   x = x_r [+] d,
// and elsewhere ICP's estimate stands: on the six real KITTI scans (tests/odometry), a plane
// step in every direction made the frame-to-frame motion of a car at near-constant speed about
// four times less smooth (second differences 0.06 m against 0.016 m), their surfaces being rough.
// The covariance is that of the fused problem in every direction, Sigma_x = (I_s + I_p)^-1:
// along a corridor, the prediction's. Without a velocity yet (the first frames of a drive with
// no seeded motion) there is no prediction and no remapping, and a direction nothing
// constrains gets the failed frames' sigma. Rotations are scaled to arc length at the scan's
// RMS range throughout, so that both blocks are in metres.
//
// This treats the map as exact: Sigma_x is the uncertainty of the pose relative to the map,
// which was built from the previous poses, so it is read as that of the motion since the
// previous scan. In the tangent of the absolute pose x = x_prev * m, with x_prev fixed,
// m [+] (e_p, e_theta) = (t_m + e_p, R_m Exp(e_theta)) gives d_p = R_prev e_p and
// d_theta = e_theta: Sigma_m = A Sigma_x A^T with A = diag(R_prev^T, I). The floor
// (floor_sigma_*) is then added, see LidarOdometryConfig.
LidarOdometry::Refined LidarOdometry::refine(const Pose3& registered,
                                             const PlaneInformation& planes,
                                             const Pose3& prediction, double interval_ratio,
                                             double rms_range, double* condition) const {
  Vector6d scale;  // d = S u: u has rotations as arc length at the RMS range
  scale << 1.0, 1.0, 1.0, Eigen::Vector3d::Constant(1.0 / std::max(rms_range, 1.0));
  const double variance = config_.plane_sigma_scale * config_.plane_sigma_scale *
                          std::max(planes.residual_variance, 1e-12);
  const Matrix6d scan = scale.asDiagonal() * planes.information * scale.asDiagonal() / variance;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> scan_eigen(scan);
  const Vector6d lambda = scan_eigen.eigenvalues();
  *condition = lambda(5) > 0.0 ? std::max(lambda(0), 0.0) / lambda(5) : 0.0;

  Vector6d prior = Vector6d::Zero();
  if (has_velocity_) {
    // Departures from constant velocity grow with the square of the time predicted over.
    const double growth = std::max(1.0, interval_ratio * interval_ratio);
    const double sigma_t = growth * config_.prediction_sigma_translation;
    const double sigma_r =
        growth * config_.prediction_sigma_rotation_deg * kDegree * std::max(rms_range, 1.0);
    prior << Eigen::Vector3d::Constant(1.0 / (sigma_t * sigma_t)),
        Eigen::Vector3d::Constant(1.0 / (sigma_r * sigma_r));
  }
  // No direction less certain than a failed frame.
  const double least = 1.0 / (config_.failed_sigma_translation * config_.failed_sigma_translation);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(
      Matrix6d(scan + Matrix6d(prior.asDiagonal())));
  const Vector6d information = eigen.eigenvalues().cwiseMax(least);
  const Matrix6d covariance_u = eigen.eigenvectors() * information.cwiseInverse().asDiagonal() *
                                eigen.eigenvectors().transpose();
  const Vector6d towards_prediction =
      scale.cwiseInverse().asDiagonal() * localCoordinates(registered, prediction);
  const Vector6d gradient_u = scale.asDiagonal() * planes.gradient / variance;
  const Vector6d full_step = covariance_u * (prior.asDiagonal() * towards_prediction - gradient_u);
  // P_weak: the directions the scan knows poorly, compared with the prediction.
  Matrix6d weak = Matrix6d::Zero();
  for (int i = 0; i < 6; ++i) {
    const Vector6d v = scan_eigen.eigenvectors().col(i);
    const double predicted = v.dot(prior.asDiagonal() * v);
    if (predicted > 0.0 && lambda(i) < config_.remap_information_ratio * predicted) {
      weak += v * v.transpose();
    }
  }
  const Vector6d step_u = weak * full_step;

  Refined out;
  out.pose = retract(registered, scale.asDiagonal() * step_u);
  const Matrix6d pose_covariance = scale.asDiagonal() * covariance_u * scale.asDiagonal();
  Matrix6d A = Matrix6d::Identity();
  A.topLeftCorner<3, 3>() = last_pose_.linear().transpose();
  out.covariance = A * pose_covariance * A.transpose();
  out.covariance += floorCovariance(config_);
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose());
  return out;
}

}  // namespace pidloc::odometry
