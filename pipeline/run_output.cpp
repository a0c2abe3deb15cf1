#include "pidloc/pipeline/run_output.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "pidloc/backend/g2o_writer.h"
#include "pidloc/eval/trajectory_metrics.h"
#include "pidloc/eval/trajectory_plots.h"
#include "pidloc/io/atomic_file.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/pipeline/map_plot.h"
#include "pidloc/pipeline/run_evaluation.h"
#include "pidloc/pipeline/run_report.h"

namespace pidloc {
namespace fs = std::filesystem;
namespace {

// Odometry alone, online (what the vehicle knew at each frame: causal) and fused (smoothed once
// the run is over), and, for a drive with ground truth, their errors against it.
struct Estimates {
  std::vector<Pose3> odometry, online;
  EstimateEvaluation odometry_eval, online_eval, fused_eval;
};

bool hasTruth(const FinishedRun& run) {
  return !run.truth.empty();
}

Estimates evaluate(const FinishedRun& run) {
  Estimates e;
  for (const FusionFrame& f : run.frames) {
    e.odometry.push_back(f.odometry_pose);
    e.online.push_back(f.online_pose);
  }
  if (!hasTruth(run)) return e;
  e.fused_eval = evaluateEstimate(run.fused, run.truth, run.stamps);
  e.online_eval = evaluateEstimate(e.online, run.truth, run.stamps);
  e.odometry_eval = evaluateEstimate(e.odometry, run.truth, run.stamps);
  return e;
}

void writeTrajectories(const FinishedRun& run, const Estimates& e, const fs::path& folder) {
  const std::pair<const char*, const std::vector<Pose3>*> outputs[] = {
      {"fused", &run.fused},
      {"online", &e.online},
      {"odometry", &e.odometry},
      {"ground_truth", &run.truth}};
  for (const auto& [name, poses] : outputs) {
    if (poses->empty()) continue;  // a drive without ground truth
    const Trajectory t = withStamps(*poses, run.stamps);
    writeTrajectory(folder / (std::string(name) + ".txt"), t, TrajectoryFormat::kKitti);
    writeTrajectory(folder / (std::string(name) + ".tum"), t, TrajectoryFormat::kTum);
  }
}

void writeCsvs(const FinishedRun& run, const fs::path& folder) {
  const std::vector<Pose3>* truth = hasTruth(run) ? &run.truth : nullptr;
  writeFileAtomically(folder / "fixes.csv", fixesCsv(run.frames, truth));
  writeFileAtomically(folder / "online.csv", onlineCsv(run.frames, truth));
  writeFileAtomically(folder / "gravity.csv", gravityCsv(run.frames, truth));
  writeFileAtomically(folder / "searches.csv",
                      searchesCsv(run.frames, truth, run.config.relocalization.probes,
                                  run.config.relocalization.passes));
}

// {"resident_mb": [{"frame", "mb"}...], "peak_resident_mb"}: the process as the run went.
nlohmann::json memoryToJson(const FinishedRun& run) {
  nlohmann::json samples = nlohmann::json::array();
  for (const auto& [frame, mb] : run.resident_mb) samples.push_back({{"frame", frame}, {"mb", mb}});
  return {{"resident_mb", samples},
          {"peak_resident_mb",
           run.peak_resident_mb ? nlohmann::json(*run.peak_resident_mb) : nlohmann::json(nullptr)}};
}

// What only a ground truth can say, the errors and the covariances' honesty: null for a drive
// without one, so that readers find every key in every run.
nlohmann::json truthMetrics(const FinishedRun& run, const Estimates& e) {
  const FusionConfig& c = run.config;
  const std::vector<FusionFrame>& f = run.frames;
  const auto measured = [&](auto&& compute) {
    return hasTruth(run) ? nlohmann::json(compute()) : nlohmann::json(nullptr);
  };
  return {
      {"fused", measured([&] { return e.fused_eval.json; })},
      {"online", measured([&] { return e.online_eval.json; })},
      {"odometry", measured([&] { return e.odometry_eval.json; })},
      {"odometry_to_fused_horizontal_rmse_ratio",
       measured([&] { return improvementRatio(e.odometry_eval, e.fused_eval); })},
      {"odometry_to_online_horizontal_rmse_ratio",
       measured([&] { return improvementRatio(e.odometry_eval, e.online_eval); })},
      {"fix_refinement", measured([&] { return fixRefinementToJson(f, run.truth); })},
      {"fix_error_correlation", measured([&] { return fixErrorCorrelationToJson(f, run.truth); })},
      {"online_consistency", measured([&] { return onlineConsistencyToJson(f, run.truth); })},
      {"odometry_consistency", measured([&] { return odometryConsistencyToJson(f, run.truth); })},
      {"relocalization",
       measured([&] { return relocalizationToJson(f, run.truth, c.relocalization); })}};
}

nlohmann::json metrics(const FinishedRun& run, const Estimates& e) {
  const FusionConfig& c = run.config;
  const std::vector<FusionFrame>& f = run.frames;
  const std::vector<Pose3>* truth = hasTruth(run) ? &run.truth : nullptr;
  nlohmann::json out = {
      {"sequence", fs::absolute(run.sequence).string()},
      {"map", fs::absolute(run.map).string()},
      {"dem", run.dem.empty() ? nlohmann::json(nullptr) : nlohmann::json(fs::absolute(run.dem))},
      {"map_frame",
       {{"map", run.map_provenance},
        {"dem", run.dem.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.dem_provenance)},
        {"dem_heights",
         run.dem.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.dem_heights)}}},
      {"model", fs::absolute(run.model).string()},
      {"frames", f.size()},
      {"complete", run.complete},
      {"last_frame", f.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.back().index)},
      {"ground_truth", truth != nullptr},
      {"fixes", fixesToJson(f)},
      {"fix_error_model",
       {{"echo_slope_xy", c.localization.fix_errors.echo_slope_xy},
        {"echo_slope_yaw", c.localization.fix_errors.echo_slope_yaw},
        {"covariance_inflation", c.localization.fix_errors.covariance_inflation}}},
      {"measurements", measurementsToJson(f)},
      {"gaps", gapsToJson(f)},
      {"gravity", gravityToJson(f, truth)},
      {"odometry_check", odometryCheckToJson(f, truth)},
      {"height", heightToJson(f, truth, c.elevation.body_height_m)},
      {"timings", timingsToJson(f, run.wall_seconds)},
      {"memory", memoryToJson(run)},
      {"initial_fix",
       {{"error_x_m", c.initial_fix.error_x_m},
        {"error_y_m", c.initial_fix.error_y_m},
        {"error_yaw_deg", c.initial_fix.error_yaw_deg}}},
      {"odometry_fault",
       {{"first_frame", c.odometry_fault.first_frame},
        {"frames", c.odometry_fault.frames},
        {"along_m", c.odometry_fault.along_m}}}};
  out.update(truthMetrics(run, e));
  return out;
}

std::vector<Eigen::Vector2d> planar(const std::vector<Pose3>& poses) {
  std::vector<Eigen::Vector2d> p;
  for (const Pose3& x : poses) p.push_back(x.translation().head<2>());
  return p;
}

void plotOverMap(const FinishedRun& run, const Estimates& e, const SatelliteMap& map,
                 const fs::path& path) {
  std::vector<Eigen::Vector2d> accepted_fixes, rejected_fixes, searches, lookalikes, overrules,
      losses, recoveries, reanchors;
  for (const FusionFrame& f : run.frames) {
    if (f.search && f.search->overruled) overrules.push_back(f.search->grid->pose.translation());
    if (f.search && f.search->found) {
      (f.search->lookalike() ? lookalikes : searches)
          .push_back(f.search->found->pose.translation());
    }
    for (const LockEvent& event : f.lock_events) {
      (event.kind == LockEvent::Kind::kLost         ? losses
       : event.kind == LockEvent::Kind::kReanchored ? reanchors
                                                    : recoveries)
          .push_back(f.online_pose.translation().head<2>());
    }
    if (!f.fix || !f.fix->measured) continue;
    (f.fix->decision == GateDecision::kAccepted ? accepted_fixes : rejected_fixes)
        .push_back(f.fix->measured->translation());
  }
  std::vector<MapTrack> lines = {
      {"LiDAR odometry", planar(e.odometry), cv::Scalar(60, 60, 230), 2},
      {"fused (odometry + PIDLoc)", planar(run.fused), cv::Scalar(250, 180, 40), 2}};
  if (hasTruth(run)) {
    lines.insert(lines.begin(), {"ground truth", planar(run.truth), cv::Scalar(80, 220, 80), 3});
  }
  writeTrajectoriesOverMap(path, map, lines,
                           {{"PIDLoc fix, accepted", accepted_fixes, cv::Scalar(0, 255, 255)},
                            {"PIDLoc fix, rejected", rejected_fixes, cv::Scalar(255, 0, 255)},
                            {"relocalization search", searches, cv::Scalar(255, 255, 255)},
                            {"search set aside (look-alike)", lookalikes, cv::Scalar(0, 140, 255)},
                            {"window overruled by the grid", overrules, cv::Scalar(255, 0, 0)},
                            {"lock lost", losses, cv::Scalar(0, 0, 255)},
                            {"relocalized", recoveries, cv::Scalar(0, 160, 0)},
                            {"re-anchored by agreeing fixes", reanchors, cv::Scalar(160, 0, 160)}},
                           run.drive_name);
}

void plotOverDistance(const FinishedRun& run, const Estimates& e, const fs::path& plots) {
  const std::vector<double> distance = eval::travelledDistances(run.truth);
  const std::string& drive = run.drive_name;
  eval::writeErrorOverDistancePlot(plots / "ape_over_distance.png",
                                   {{"LiDAR odometry", distance, e.odometry_eval.horizontal_m},
                                    {"online (causal)", distance, e.online_eval.horizontal_m},
                                    {"fused", distance, e.fused_eval.horizontal_m}},
                                   "horizontal position error, " + drive, "horizontal APE (m)");
  eval::writeErrorOverDistancePlot(
      plots / "height_over_distance.png",
      {{"LiDAR odometry", distance, e.odometry_eval.height_m},
       {run.dem.empty() ? "fused (no DEM: odometry's height)" : "fused (with the DEM)", distance,
        e.fused_eval.height_m}},
      "height error, " + drive, "|z error| (m)");
  // Roll and pitch together: the angle between the estimated and the true up direction.
  eval::writeErrorOverDistancePlot(plots / "tilt_over_distance.png",
                                   {{"LiDAR odometry", distance, e.odometry_eval.tilt_deg},
                                    {"fused (with gravity)", distance, e.fused_eval.tilt_deg}},
                                   "roll and pitch: angle to the true up direction, " + drive,
                                   "tilt error (deg)");
}

std::string summary(const FinishedRun& run, const Estimates& e, const fs::path& folder) {
  const nlohmann::json fixes = fixesToJson(run.frames);
  const double fused = e.fused_eval.horizontal_rmse, odometry = e.odometry_eval.horizontal_rmse;
  const std::size_t frames = run.frames.size();
  const std::string errors =
      hasTruth(run)
          ? fmt::format("horizontal ATE RMSE fused {:.3f} m, odometry only {:.3f} m (ratio {:.1f})",
                        fused, odometry, fused > 0 ? odometry / fused : 0.0)
          : std::string("no ground truth: no errors computed");
  return fmt::format(
      "run: {} frames in {:.1f} s ({:.1f} Hz); fixes {} accepted of {} attempted\n"
      "  {}\n"
      "  results in {} (metrics.json, fused.txt, plots/trajectory_map.png)\n",
      frames, run.wall_seconds, run.wall_seconds > 0 ? frames / run.wall_seconds : 0.0,
      fixes["accepted"].get<int>(), fixes["attempted"].get<int>(), errors, folder.string());
}

}  // namespace

std::string writeRunFolder(const FinishedRun& run, const SatelliteMap& map, const fs::path& folder,
                           const fs::path& destination) {
  const Estimates estimates = evaluate(run);
  fs::create_directories(folder / "plots");
  writeTrajectories(run, estimates, folder);
  writeCsvs(run, folder);
  writeFileAtomically(folder / "metrics.json", metrics(run, estimates).dump(2) + "\n");
  writeG2o(run.drive_graph, (folder / "graph.g2o").string());
  // Pictures are best-effort: a map block that cannot be read (a truncated GeoTIFF) must not
  // lose the trajectories and metrics written above. What failed is said, in the summary too.
  std::string plots_note;
  try {
    plotOverMap(run, estimates, map, folder / "plots" / "trajectory_map.png");
    if (hasTruth(run)) plotOverDistance(run, estimates, folder / "plots");  // errors need truth
  } catch (const std::exception& e) {
    spdlog::warn("plots not written: {}", e.what());
    plots_note = fmt::format("  plots not written: {}\n", e.what());
  }
  return summary(run, estimates, destination) + plots_note;
}

}  // namespace pidloc
