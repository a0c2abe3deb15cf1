#pragma once
// Test and benchmark support: KITTI ground truth in a vehicle frame, simulated drifting odometry
// and noisy absolute fixes along it, the smoother run over it, and the figures we judge it by.
// Header-only; the backend library itself stays free of pidloc::io, its tests read KITTI with it.

#include <cmath>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/io/trajectory.h"

namespace pidloc::fusion_sim {

// KITTI odometry poses (camera 0: x right, y down, z forward), read by pidloc's own reader and
// returned in the vehicle convention (x forward, y left, z up), T = C T_cam C^-1, so the first
// pose stays the identity and the drive lies in the x-y plane.
inline std::vector<Pose3> loadKittiPoses(const std::string& path, size_t max_poses = 0) {
  const Trajectory camera = readTrajectory(path, TrajectoryFormat::kKitti);
  Pose3 axes = Pose3::Identity();
  axes.linear() = vehicleFromCameraAxes();
  std::vector<Pose3> poses;
  for (const Pose3& pose : camera.poses) {
    poses.push_back(axes * pose * axes.inverse());
    if (max_poses && poses.size() == max_poses) break;
  }
  return poses;
}

struct SimulationConfig {
  // Odometry: scale bias + noise in translation, yaw bias + noise in rotation (per metre).
  double scale_bias = 0.005;
  double translation_noise = 0.01;  // sigma per axis, fraction of the step length
  double yaw_bias_deg_per_m = 0.003;
  double yaw_noise_deg_per_m = 0.04;   // sigma, times the step length
  double tilt_noise_deg_per_m = 0.01;  // roll and pitch sigma (LiDAR sees the ground)
  // What the odometry reports, per axis: deliberately above the white noise, because a white
  // model must also absorb the bias over the few tens of metres between fixes.
  double reported_translation_fraction = 0.03;
  double reported_yaw_deg_per_m = 0.12;
  double reported_tilt_deg_per_m = 0.015;
  // Absolute fixes.
  double fix_spacing_m = 10.0;
  double fix_sigma_m = 1.5;
  double fix_sigma_deg = 1.5;
  double outlier_fraction = 0.0;
  double outlier_offset_m = 30.0;
  unsigned seed = 7;
};

struct Frame {
  Pose3 odometry;  // measured T_{i-1}^-1 T_i
  Matrix6d odometry_covariance;
  std::optional<AbsoluteMeasurement> fix;
  bool fix_is_outlier = false;
};

// frames[0] has no odometry (it is the initial pose).
inline std::vector<Frame> simulate(const std::vector<Pose3>& truth, const SimulationConfig& c) {
  constexpr double kDeg = M_PI / 180.0;
  std::mt19937 rng(c.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Frame> frames(truth.size());
  double travelled = 0.0, next_fix = c.fix_spacing_m;
  for (size_t i = 1; i < truth.size(); ++i) {
    const Pose3 step = truth[i - 1].inverse() * truth[i];
    const double d = step.translation().norm();
    Eigen::Vector3d n_t(normal(rng), normal(rng), normal(rng));
    Eigen::Vector3d n_r(normal(rng), normal(rng), normal(rng));
    Pose3 measured = Pose3::Identity();
    measured.translation() =
        (1.0 + c.scale_bias) * step.translation() + (c.translation_noise * d + 1e-4) * n_t;
    const Eigen::Vector3d sigma_r(c.tilt_noise_deg_per_m, c.tilt_noise_deg_per_m,
                                  c.yaw_noise_deg_per_m);
    const Eigen::Vector3d rotation_error =
        (sigma_r * kDeg * d + Eigen::Vector3d::Constant(1e-6)).cwiseProduct(n_r) +
        Eigen::Vector3d(0, 0, c.yaw_bias_deg_per_m * kDeg * d);
    measured.linear() = step.linear() * expSO3(rotation_error);
    Frame& f = frames[i];
    f.odometry = measured;
    Vector6d sigmas;
    sigmas.head<3>().setConstant(c.reported_translation_fraction * d + 2e-4);
    sigmas.tail<3>() = Eigen::Vector3d(c.reported_tilt_deg_per_m, c.reported_tilt_deg_per_m,
                                       c.reported_yaw_deg_per_m) *
                           kDeg * d +
                       Eigen::Vector3d::Constant(2e-6);
    f.odometry_covariance = sigmas.cwiseProduct(sigmas).asDiagonal();
    travelled += d;
    if (travelled >= next_fix) {
      next_fix += c.fix_spacing_m;
      const Pose2 t = toPose2(truth[i]);
      AbsoluteMeasurement fix;
      fix.pose = {t.x + c.fix_sigma_m * normal(rng), t.y + c.fix_sigma_m * normal(rng),
                  wrapAngle(t.yaw + c.fix_sigma_deg * kDeg * normal(rng))};
      // Both draws always happen, so a run with outliers sees the same noise as one without.
      const bool outlier = uniform(rng) < c.outlier_fraction;
      const double direction = 2.0 * M_PI * uniform(rng);
      if (outlier) {
        fix.pose.x = t.x + c.outlier_offset_m * std::cos(direction);
        fix.pose.y = t.y + c.outlier_offset_m * std::sin(direction);
        f.fix_is_outlier = true;
      }
      fix.covariance = Eigen::Vector3d(c.fix_sigma_m * c.fix_sigma_m, c.fix_sigma_m * c.fix_sigma_m,
                                       std::pow(c.fix_sigma_deg * kDeg, 2))
                           .asDiagonal();
      f.fix = fix;
    }
  }
  return frames;
}

inline Matrix6d initialCovariance() {
  return (Vector6d() << 0.01, 0.01, 0.01, 1e-6, 1e-6, 1e-6).finished().asDiagonal();
}

inline std::vector<Pose3> deadReckoning(const Pose3& start, const std::vector<Frame>& frames) {
  std::vector<Pose3> out = {start};
  for (size_t i = 1; i < frames.size(); ++i) out.push_back(out.back() * frames[i].odometry);
  return out;
}

struct FusionRun {
  std::vector<Pose3> online;      // each frame's estimate right after its update
  std::map<Key, Pose3> smoothed;  // keyframes, as they left the window
  double nees_sum = 0.0, nees_planar_sum = 0.0;
  int nees_count = 0;
  int fixes = 0, fixes_accepted = 0, outliers = 0, outliers_accepted = 0;
  double nees() const { return nees_sum / std::max(nees_count, 1); }
  double neesPlanar() const { return nees_planar_sum / std::max(nees_count, 1); }
};

// Runs the smoother; NEES over keyframes after the first `nees_warmup` (6-DoF and x, y, yaw).
inline FusionRun runFusion(const std::vector<Pose3>& truth, const std::vector<Frame>& frames,
                           const SmootherConfig& config = {}, size_t nees_warmup = 50) {
  KeyframeSmoother smoother(config);
  smoother.initialize(0, truth[0], initialCovariance());
  FusionRun run;
  run.online.push_back(truth[0]);
  for (size_t i = 1; i < frames.size(); ++i) {
    const SmootherUpdate u = smoother.addFrame(static_cast<Key>(i), frames[i].odometry,
                                               frames[i].odometry_covariance, frames[i].fix);
    run.online.push_back(u.pose);
    if (frames[i].fix) {
      ++run.fixes;
      const bool accepted = u.absolute == GateDecision::kAccepted;
      run.fixes_accepted += accepted;
      run.outliers += frames[i].fix_is_outlier;
      run.outliers_accepted += frames[i].fix_is_outlier && accepted;
    }
    if (u.keyframe && i > nees_warmup) {
      const Vector6d e = localCoordinates(u.pose, truth[i]);
      run.nees_sum += e.dot(u.covariance.ldlt().solve(e));
      Eigen::Vector3d planar(e(0), e(1), e(5));
      Eigen::Matrix3d p;
      const int idx[3] = {0, 1, 5};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) p(r, c) = u.covariance(idx[r], idx[c]);
      run.nees_planar_sum += planar.dot(p.ldlt().solve(planar));
      ++run.nees_count;
    }
  }
  run.smoothed = smoother.window().trajectory();
  return run;
}

// Root-mean-square translation error over frames [begin, end) (no alignment: the map frame is
// shared). `horizontal`: x and y only -- what the satellite fixes observe; z is odometry's alone.
inline double ateRmse(const std::vector<Pose3>& truth, const std::vector<Pose3>& estimate,
                      size_t begin = 0, size_t end = 0, bool horizontal = false) {
  if (end == 0) end = truth.size();
  double sum = 0.0;
  for (size_t i = begin; i < end; ++i) {
    Eigen::Vector3d e = truth[i].translation() - estimate[i].translation();
    if (horizontal) e.z() = 0.0;
    sum += e.squaredNorm();
  }
  return std::sqrt(sum / std::max<size_t>(end - begin, 1));
}

inline double ateRmse(const std::vector<Pose3>& truth, const std::map<Key, Pose3>& estimate) {
  double sum = 0.0;
  for (const auto& [key, pose] : estimate) {
    sum += (truth[key].translation() - pose.translation()).squaredNorm();
  }
  return std::sqrt(sum / std::max<size_t>(estimate.size(), 1));
}

// KITTI devkit errors (t_err %, r_err deg/m): segments of 100, 200, ..., 800 m starting every 10th
// frame; |translation error of the segment's relative pose| / length, averaged over segments.
struct KittiSegmentError {
  double translation_percent = 0.0;
  double rotation_deg_per_m = 0.0;
};
inline KittiSegmentError kittiSegmentError(const std::vector<Pose3>& truth,
                                           const std::vector<Pose3>& estimate) {
  std::vector<double> distance = {0.0};
  for (size_t i = 1; i < truth.size(); ++i) {
    distance.push_back(distance.back() +
                       (truth[i].translation() - truth[i - 1].translation()).norm());
  }
  double sum = 0.0, rotation_sum = 0.0;
  int count = 0;
  for (size_t first = 0; first < truth.size(); first += 10) {
    for (int length = 100; length <= 800; length += 100) {
      size_t last = first;
      while (last < truth.size() && distance[last] < distance[first] + length) ++last;
      if (last >= truth.size()) continue;
      const Pose3 t = truth[first].inverse() * truth[last];
      const Pose3 e = estimate[first].inverse() * estimate[last];
      const Pose3 error = t.inverse() * e;
      sum += error.translation().norm() / length;
      rotation_sum += logSO3(error.linear()).norm() * 180.0 / M_PI / length;
      ++count;
    }
  }
  return {100.0 * sum / std::max(count, 1), rotation_sum / std::max(count, 1)};
}

inline std::string kittiPosesPath(const std::string& shared_data, const std::string& sequence) {
  return shared_data + "/kitti_odometry_gt/poses/" + sequence + ".txt";
}

}  // namespace pidloc::fusion_sim
