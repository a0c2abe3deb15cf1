#pragma once
// The forms in which trajectory metrics leave the program: the JSON object of shared/DESIGN.md
// (also what `pidloc run` nests under "fused" and "odometry"), a one-line human summary, and the
// Markdown / CSV tables of batch evaluations, one row per sequence, as papers print them.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pidloc/eval/trajectory_evaluation.h"

namespace pidloc::eval {

// Keys (DESIGN.md): poses, alignment, ape_trans_m {rmse, mean, median, max},
// rpe_trans_m {rmse, mean}, rpe_rot_deg {rmse, mean}, kitti_t_err_pct, kitti_r_err_deg_per_100m.
// Also, additively: rpe_delta, alignment_scale, kitti_segments, associated_by_timestamp,
// warnings. A figure that could not be computed (too short a trajectory) is null.
nlohmann::json evaluationToJson(const TrajectoryEvaluation& evaluation);

// "271 poses, align se3: APE rmse 0.512 m (mean ..., median ..., max ...), RPE(1) ..."
std::string evaluationSummary(const TrajectoryEvaluation& evaluation);

struct NamedEvaluation {
  std::string name;
  TrajectoryEvaluation evaluation;
};

// Columns: name, poses, ape_rmse (m), rpe_trans_rmse (m), rpe_rot_rmse (deg), t_err (%),
// r_err (deg/100 m). Figures that could not be computed: "n/a" in Markdown, empty in CSV.
std::string markdownTable(const std::vector<NamedEvaluation>& rows);
std::string csvTable(const std::vector<NamedEvaluation>& rows);

}  // namespace pidloc::eval
