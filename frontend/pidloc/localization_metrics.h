#pragma once
// Single-frame localization metrics of the cross-view protocol (HighlyAccurate / PIDLoc) with
// the JSON keys of shared/DESIGN.md (`pidloc eval`).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/refinement.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

struct FrameError {
  double position_m = 0;      // |estimate - truth| in the plane
  double lateral_m = 0;       // across the ground-truth heading
  double longitudinal_m = 0;  // along the ground-truth heading
  double along_m = 0;         // the same, signed: > 0 when the estimate is ahead of the truth
  double across_m = 0;        // signed: > 0 when the estimate is left of the truth
  double yaw_deg = 0;         // wrapped to [0, 180]
  double latency_ms = 0;
  std::optional<double> nees;     // with a covariance only
  std::optional<bool> inside_95;  // NEES below the 95 % chi-square bound (3 DoF)
  // Each axis's squared error over its marginal variance, along and across the estimate's
  // heading and in yaw: the covariance head's are diagonal in that frame, so for them the three
  // sum to the NEES and show which axis a miscalibration lies on.
  std::optional<Eigen::Vector3d> nees_axes;
  // With the pose the estimate started from: both errors, for the refinement figures.
  std::optional<RefinementSample> refinement;
};

FrameError frameError(const Pose2& estimate, const Pose2& truth, double latency_ms,
                      const std::optional<Eigen::Matrix3d>& covariance = std::nullopt,
                      const std::optional<Pose2>& start = std::nullopt);

struct LocalizationMetrics {
  std::size_t samples = 0;
  double position_mean = 0, position_median = 0;
  double lateral_recall_1m = 0, lateral_recall_5m = 0;
  double longitudinal_recall_1m = 0, longitudinal_recall_5m = 0;
  double yaw_mean = 0, yaw_median = 0;
  double yaw_recall_1deg = 0, yaw_recall_5deg = 0;
  double latency_median_ms = 0;
  std::optional<double> nees_mean, coverage_95;  // only when every frame has a covariance
  std::optional<Refinement> refinement;          // only when every frame has its start
};

LocalizationMetrics summarize(const std::vector<FrameError>& errors);

// The fraction of errors strictly below `limit`: the protocol's recall (lateral recall @1 m is
// recall(lateral errors, 1.0)). Evaluated over a range of limits it is the recall curve that
// `pidloc eval --plot` draws. 0 for no errors.
double recall(const std::vector<double>& errors, double limit);
// The median (the mean of the middle two for an even count); 0 for no values.
double median(std::vector<double> values);

// One frame per line, for plots and per-frame analysis: position_m, lateral_m,
// longitudinal_m, yaw_deg, latency_ms, nees (empty without a covariance), then with the start:
// start_position_m, start_yaw_deg, error_x_m, error_y_m, start_error_x_m, start_error_y_m,
// error_yaw_deg, start_error_yaw_deg (the last six signed: estimate or start minus truth), and
// then along_m, across_m (signed, in the true heading's frame: a bias along the road shows), and
// last nees_along, nees_across, nees_yaw (empty without a covariance; FrameError::nees_axes).
std::string frameErrorsCsv(const std::vector<FrameError>& errors);

// Covariance calibration: the scalar s for which Sigma' = s Sigma gives a mean NEES equal to the
// 3 degrees of freedom on these frames (s = mean NEES / 3; NEES scales as 1/s). Matching the
// mean, not a quantile, because the back end's least squares weighs each fix by its inverse
// covariance: a factor is consistent on average when its expected chi-square is its DoF.
// Frames without a covariance are a std::invalid_argument.
double meanMatchingCovarianceScale(const std::vector<FrameError>& errors);
// The same frames as if every covariance had been multiplied by `scale`.
std::vector<FrameError> withCovarianceScaled(std::vector<FrameError> errors, double scale);
// Keys exactly as shared/DESIGN.md `eval`; covariance keys only when present; "refinement"
// (refinement.h) when every frame has its start.
std::string toJson(const LocalizationMetrics& metrics);

}  // namespace pidloc
