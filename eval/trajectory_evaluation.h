#pragma once
// One call that turns a ground truth and an estimate into every figure `pidloc traj-eval`
// reports: association, alignment, APE, RPE and the KITTI segment errors.
//
// The alignment found for APE is also applied before RPE and the KITTI errors. A rigid (se3)
// alignment leaves both unchanged, so `none` and `se3` give the devkit's numbers; `sim3` makes
// them the scale-corrected figures monocular methods report.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/eval/kitti_odometry_metrics.h"
#include "pidloc/eval/trajectory_association.h"
#include "pidloc/eval/trajectory_metrics.h"

namespace pidloc::eval {

struct TrajectoryEvaluationOptions {
  Alignment alignment = Alignment::kNone;
  RelativePoseErrorOptions rpe;
  double max_time_difference = 0.01;  // seconds, for trajectories that both carry stamps
};

struct TrajectoryEvaluation {
  std::size_t poses = 0;  // pairs of poses evaluated (after association)
  bool associated_by_timestamp = false;
  // With timestamps: the estimate's poses that found no ground-truth pose within the tolerance
  // (they are not scored), and the share of the ground truth's time span the pairs cover.
  std::size_t unmatched_estimate_poses = 0;
  double ground_truth_coverage = 1.0;
  Alignment alignment = Alignment::kNone;
  std::size_t rpe_delta = 1;
  AssociatedPoses pairs;              // ground truth and raw estimate, paired
  AbsolutePoseError ape;              // holds the aligned estimate and the per-pose errors
  RelativePoseError rpe;              // empty when there are fewer than delta + 1 poses
  KittiOdometryErrors kitti;          // no segments when the ground truth is shorter than 100 m
  std::vector<std::string> warnings;  // figures that could not be computed, and why
};

// Throws std::invalid_argument for an empty trajectory, trajectories of different lengths that
// must be paired by index, or stamps that never match. Too short for RPE or KITTI, estimate
// poses left unpaired, or pairs covering less than 99 % of the ground truth's time span: a
// warning that says how many (incompleteWarnings() lists the last two).
TrajectoryEvaluation evaluateTrajectory(const Trajectory& ground_truth, const Trajectory& estimate,
                                        const TrajectoryEvaluationOptions& options = {});

// The reasons an evaluation scored only part of its trajectories (`traj-eval --strict` fails on
// them); empty when every estimate pose was paired and the pairs span the ground truth.
std::vector<std::string> incompleteWarnings(const TrajectoryEvaluation& evaluation);

}  // namespace pidloc::eval
