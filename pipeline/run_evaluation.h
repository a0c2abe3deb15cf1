#pragma once
// A run's estimate (fused, online or odometry alone) against the drive's truth, in the map frame
// with no alignment: the point of `pidloc run` is where the car is. The satellite view fixes east,
// north and heading, gravity roll and pitch, and a DEM (when the run has one) height, so the
// horizontal error is the headline; the 3-D figures are traj-eval's keys beside it.

#include <nlohmann/json.hpp>
#include <vector>

#include "pidloc/geometry/pose.h"
#include "pidloc/io/trajectory.h"

namespace pidloc {

// The first poses.size() of `stamps` beside `poses` (a run that stopped early has fewer poses).
Trajectory withStamps(const std::vector<Pose3>& poses, const std::vector<double>& stamps);

struct EstimateEvaluation {
  // Per frame, for the plots over distance.
  std::vector<double> horizontal_m;  // |x-y error|
  std::vector<double> height_m;      // |z error|
  std::vector<double> tilt_deg;      // angle between the estimated and the true up direction
  double horizontal_rmse = 0.0;
  // traj-eval's keys (eval::evaluationToJson) and ape_horizontal_m {rmse, mean, median, max}.
  nlohmann::json json;
};

// `estimate`, `truth` and `stamps` hold one entry per frame.
EstimateEvaluation evaluateEstimate(const std::vector<Pose3>& estimate,
                                    const std::vector<Pose3>& truth,
                                    const std::vector<double>& stamps);

// odometry's horizontal RMSE over `estimate`'s: how many times better than odometry alone
// (null when the estimate's RMSE is 0).
nlohmann::json improvementRatio(const EstimateEvaluation& odometry,
                                const EstimateEvaluation& estimate);

}  // namespace pidloc
