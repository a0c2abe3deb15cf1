#include "pidloc/pipeline/run_evaluation.h"

#include <cmath>

#include "pidloc/eval/error_statistics.h"
#include "pidloc/eval/trajectory_evaluation.h"
#include "pidloc/eval/trajectory_report.h"
namespace pidloc {

Trajectory withStamps(const std::vector<Pose3>& poses, const std::vector<double>& stamps) {
  Trajectory t;
  t.poses = poses;
  t.stamps.assign(stamps.begin(), stamps.begin() + long(poses.size()));
  return t;
}

EstimateEvaluation evaluateEstimate(const std::vector<Pose3>& estimate,
                                    const std::vector<Pose3>& truth,
                                    const std::vector<double>& stamps) {
  EstimateEvaluation out;
  out.json = eval::evaluationToJson(
      eval::evaluateTrajectory(withStamps(truth, stamps), withStamps(estimate, stamps)));
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const Eigen::Vector3d d = estimate[i].translation() - truth[i].translation();
    out.horizontal_m.push_back(d.head<2>().norm());
    out.height_m.push_back(std::abs(d.z()));
    out.tilt_deg.push_back(
        angleBetween(upInBody(estimate[i].linear()), upInBody(truth[i].linear())) * 180.0 / M_PI);
  }
  const eval::ErrorStatistics e = eval::summarizeErrors(out.horizontal_m);
  out.horizontal_rmse = e.rmse;
  out.json["ape_horizontal_m"] = {
      {"rmse", e.rmse}, {"mean", e.mean}, {"median", e.median}, {"max", e.max}};
  return out;
}

nlohmann::json improvementRatio(const EstimateEvaluation& odometry,
                                const EstimateEvaluation& estimate) {
  return estimate.horizontal_rmse > 0
             ? nlohmann::json(odometry.horizontal_rmse / estimate.horizontal_rmse)
             : nlohmann::json(nullptr);
}

}  // namespace pidloc
