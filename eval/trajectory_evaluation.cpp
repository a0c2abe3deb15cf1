#include "pidloc/eval/trajectory_evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace pidloc::eval {

TrajectoryEvaluation evaluateTrajectory(const Trajectory& ground_truth, const Trajectory& estimate,
                                        const TrajectoryEvaluationOptions& options) {
  if (options.rpe.delta == 0) throw std::invalid_argument("the RPE delta must be at least 1 frame");
  TrajectoryEvaluation result;
  result.alignment = options.alignment;
  result.rpe_delta = options.rpe.delta;
  result.pairs = associateTrajectories(ground_truth, estimate, options.max_time_difference);
  result.associated_by_timestamp = result.pairs.by_timestamp;
  result.poses = result.pairs.ground_truth.size();
  if (result.associated_by_timestamp) {
    result.unmatched_estimate_poses = estimate.size() - result.poses;
    const double span = ground_truth.stamps.back() - ground_truth.stamps.front();
    if (span > 0.0) {
      result.ground_truth_coverage =
          std::min(1.0, (result.pairs.stamps.back() - result.pairs.stamps.front()) / span);
    }
  }
  const std::vector<std::string> incomplete = incompleteWarnings(result);
  result.warnings.insert(result.warnings.end(), incomplete.begin(), incomplete.end());

  result.ape =
      absolutePoseError(result.pairs.ground_truth, result.pairs.estimate, options.alignment);
  result.rpe =
      relativePoseError(result.pairs.ground_truth, result.ape.aligned_estimate, options.rpe);
  if (result.rpe.empty()) {
    result.warnings.push_back(
        "RPE not computed: " + std::to_string(result.poses) +
        " poses, fewer than delta + 1 = " + std::to_string(options.rpe.delta + 1));
  }
  // Relative errors do not change under a rigid alignment, so with none or se3 these are the
  // devkit's numbers; a requested sim3 gives the scale-corrected ones (as for monocular methods).
  result.kitti = kittiOdometryErrors(result.pairs.ground_truth, result.ape.aligned_estimate);
  if (result.kitti.segments.empty()) {
    const std::vector<double> distances = travelledDistances(result.pairs.ground_truth);
    result.warnings.push_back("KITTI segment errors not computed: the ground truth covers " +
                              std::to_string(distances.back()) +
                              " m, the shortest segment needs more than 100 m");
  }
  return result;
}

std::vector<std::string> incompleteWarnings(const TrajectoryEvaluation& e) {
  std::vector<std::string> warnings;
  if (e.unmatched_estimate_poses > 0) {
    warnings.push_back(fmt::format(
        "{} of {} estimate poses have no ground-truth pose within the time tolerance and are not "
        "scored",
        e.unmatched_estimate_poses, e.unmatched_estimate_poses + e.poses));
  }
  if (e.ground_truth_coverage < 0.99) {
    warnings.push_back(fmt::format(
        "the scored pairs cover {:.0f} % of the ground truth's time span; the rest is not scored",
        100.0 * e.ground_truth_coverage));
  }
  return warnings;
}

}  // namespace pidloc::eval
