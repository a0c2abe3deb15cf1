// pidloc run: the main job. LiDAR odometry on every scan, PIDLoc against the satellite map
// every few metres, fused in the sliding-window smoother; no GNSS after one coarse fix at the
// start (pipeline/cross_view_fusion.h).
//
//   pidloc run --sequence DRIVE --out DIR [--config FILE] [--map GEOTIFF] [--dem GEOTIFF]
//              [--model M] [--max-frames N] [--quiet]
//
// The satellite map defaults to the simulator's place for it (<root>/satellite/<drive>.tif for
// <root>/raw_data/<date>/<drive>), the terrain model to <root>/satellite/<drive>_dem.tif when
// that exists (without one, height is the odometry's); the model to the shipped tracker. DIR (new
// or empty) gets, all poses being the vehicle (IMU) in the map frame:
//   fused.txt / fused.tum          the fused trajectory (fixed-lag smoothed), KITTI and TUM
//   online.txt / online.tum        the causal estimate: each frame's pose as the run knew it then
//   odometry.txt / odometry.tum    LiDAR odometry alone from the same initial fix
//   ground_truth.txt / .tum        the drive's OXTS poses, when it has them
//   fixes.csv                      every PIDLoc fix: prediction, estimate, sigmas, decision
//   gravity.csv                    every accelerometer reading: up direction, decision, error
//   graph.g2o                      the drive's pose graph (keyframes, odometry, start prior,
//                                  accepted fixes) in g2o's standard types (backend/g2o_writer.h)
//   metrics.json                   fused / online / odometry (traj-eval keys + ape_horizontal_m),
//                                  fixes, fix_refinement and fix_error_correlation, gravity,
//                                  height, gaps, timings
//   plots/trajectory_map.png       ground truth, odometry, fused over the satellite map
//   plots/ape_over_distance.png    horizontal position error against distance travelled
//   plots/height_over_distance.png height error against distance travelled
//   plots/tilt_over_distance.png   roll and pitch error against distance travelled
// The folder is written under DIR.partial<pid> and renamed when complete.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/subcommands.h"
#include "pidloc/backend/g2o_writer.h"
#include "pidloc/eval/error_statistics.h"
#include "pidloc/eval/trajectory_evaluation.h"
#include "pidloc/eval/trajectory_plots.h"
#include "pidloc/eval/trajectory_report.h"
#include "pidloc/frontend/io/atomic_file.h"
#include "pidloc/frontend/io/config_reader.h"
#include "pidloc/frontend/io/data_error.h"
#include "pidloc/frontend/io/geodesy.h"
#include "pidloc/frontend/io/progress_bar.h"
#include "pidloc/frontend/io/trajectory.h"
#include "pidloc/pipeline/cross_view_fusion.h"
#include "pidloc/pipeline/map_plot.h"
#include "pidloc/pipeline/run_evaluation.h"
#include "pidloc/pipeline/run_report.h"

namespace pidloc::apps {
namespace {
namespace fs = std::filesystem;

struct RunOptions {
  fs::path sequence, out, config, map, dem, model;
  std::size_t max_frames = 0;
  bool quiet = false;
};

fs::path defaultMap(const fs::path& drive) {
  // <root>/raw_data/<date>/<drive> -> <root>/satellite/<drive>.tif
  const fs::path d = fs::absolute(drive).lexically_normal();
  const fs::path name = d.filename().empty() ? d.parent_path().filename() : d.filename();
  const fs::path base = d.filename().empty() ? d.parent_path() : d;
  return base.parent_path().parent_path().parent_path() / "satellite" / (name.string() + ".tif");
}

fs::path defaultDem(const fs::path& drive) {  // <root>/satellite/<drive>_dem.tif
  const fs::path map = defaultMap(drive);
  return map.parent_path() / (map.stem().string() + "_dem.tif");
}

std::vector<Eigen::Vector2d> planar(const std::vector<Pose3>& poses) {
  std::vector<Eigen::Vector2d> p;
  for (const Pose3& x : poses) p.push_back(x.translation().head<2>());
  return p;
}

void runRun(const RunOptions& options) {
  FusionConfig config;
  if (!options.config.empty()) {
    ConfigFile file = ConfigFile::load(options.config);
    config = readFusionConfig(file.root());
    file.finish();
  }
  requireNewOrEmptyFolder(options.out);
  const std::unique_ptr<Sequence> sequence = Sequence::open(options.sequence);
  if (!sequence->oxts()) {
    throw DataError(options.sequence.string(), "",
                    "a KITTI raw drive with oxts/ (the start pose and the ground truth)");
  }
  const fs::path map_path = options.map.empty() ? defaultMap(options.sequence) : options.map;
  if (!fs::exists(map_path)) {
    throw DataError(map_path.string(), "", "the drive's satellite GeoTIFF (give --map)",
                    "no such file");
  }
  const SatelliteMap map = SatelliteMap::open(map_path);
  if (!map.origin()) {
    throw DataError(map_path.string(), "metadata PIDLOC_ORIGIN_LAT/LON/ALT",
                    "the map frame's geodetic origin (as `pidloc simulate` writes it)");
  }
  std::optional<ElevationMap> dem;
  fs::path dem_path = options.dem;
  if (const fs::path beside = defaultDem(options.sequence); dem_path.empty() && fs::exists(beside))
    dem_path = beside;
  if (!dem_path.empty() && config.elevation.enabled) dem = ElevationMap::open(dem_path);
  fs::path model_path = options.model;
  if (model_path.empty()) model_path = config.localization.model;
  if (model_path.empty()) model_path = PIDLOC_DEFAULT_MODEL;
  config.localization.model = model_path.string();
  const PidlocLocalizer localizer = PidlocLocalizer::load(model_path);
  std::optional<PidlocLocalizer> wide;
  if (config.relocalization.enabled) {
    if (config.relocalization.model.empty())
      config.relocalization.model = PIDLOC_DEFAULT_RELOCALIZATION_MODEL;
    wide = PidlocLocalizer::load(config.relocalization.model);
  }
  setPidlocThreads(config.localization.threads);

  // Ground truth: the OXTS (IMU = vehicle) poses in the satellite map's frame.
  const LocalEnuFrame enu(*map.origin());
  std::vector<Pose3> truth;
  for (const OxtsPacket& packet : *sequence->oxts()) truth.push_back(enu.poseOf(packet));
  const std::size_t frames =
      options.max_frames > 0 ? std::min(options.max_frames, sequence->size()) : sequence->size();
  truth.resize(frames);

  const Pose3 initial = initialFixPose(truth.front(), config.initial_fix);
  std::optional<Vector6d> twist;
  if (config.initial_fix.use_velocity) twist = twistOf(sequence->oxts()->front());
  CrossViewFusion fusion(config, *sequence, map, localizer, initial, twist, dem ? &*dem : nullptr,
                         wide ? &*wide : nullptr);
  std::vector<FusionFrame> results;
  std::optional<ProgressBar> bar;
  if (!options.quiet) bar.emplace("run", frames, "frames");
  const auto start = std::chrono::steady_clock::now();
  std::size_t accepted = 0, attempted = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    results.push_back(fusion.step());
    const FusionFrame& f = results.back();
    if (!f.warning.empty()) spdlog::warn("{}", f.warning);
    for (const LockEvent& event : f.lock_events) {
      const char* what = event.kind == LockEvent::Kind::kLost         ? "lock lost"
                         : event.kind == LockEvent::Kind::kReanchored ? "re-anchored"
                                                                      : "relocalized";
      spdlog::info("frame {}: {} ({})", f.index, what, event.reason);
    }
    if (f.fix) {
      ++attempted;
      accepted += f.fix->decision == GateDecision::kAccepted;
    }
    if (bar) {
      const double error = (f.online_pose.translation() - truth[i].translation()).head<2>().norm();
      bar->setStatus(fmt::format("fixes {}/{} error {:.2f} m", accepted, attempted, error));
      bar->advance();
    }
  }
  if (bar) bar->finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Three estimates: odometry alone; online, what the vehicle knew at each frame (causal); fused,
  // the smoothed trajectory once the run is over.
  std::vector<Pose3> odometry, online;
  for (const FusionFrame& f : results) {
    odometry.push_back(f.odometry_pose);
    online.push_back(f.online_pose);
  }
  const std::vector<Pose3> fused = fusion.smoothedTrajectory();

  const fs::path out = fs::absolute(options.out).lexically_normal();
  std::string summary;  // printed once the folder is in place
  writeFolderAtomically(out, [&](const fs::path& staging) {
    fs::create_directories(staging / "plots");
    const std::vector<double>& stamps = sequence->times();
    const std::pair<const char*, const std::vector<Pose3>*> outputs[] = {
        {"fused", &fused}, {"online", &online}, {"odometry", &odometry}, {"ground_truth", &truth}};
    for (const auto& [name, poses] : outputs) {
      const Trajectory t = withStamps(*poses, stamps);
      writeTrajectory(staging / (std::string(name) + ".txt"), t, TrajectoryFormat::kKitti);
      writeTrajectory(staging / (std::string(name) + ".tum"), t, TrajectoryFormat::kTum);
    }
    writeFileAtomically(staging / "fixes.csv", fixesCsv(results, &truth));
    writeFileAtomically(staging / "online.csv", onlineCsv(results, &truth));
    writeFileAtomically(staging / "gravity.csv", gravityCsv(results, &truth));
    writeFileAtomically(
        staging / "searches.csv",
        searchesCsv(results, &truth, config.relocalization.probes, config.relocalization.passes));

    const EstimateEvaluation fused_eval = evaluateEstimate(fused, truth, stamps);
    const EstimateEvaluation online_eval = evaluateEstimate(online, truth, stamps);
    const EstimateEvaluation odometry_eval = evaluateEstimate(odometry, truth, stamps);
    nlohmann::json metrics = {
        {"sequence", fs::absolute(options.sequence).string()},
        {"map", fs::absolute(map_path).string()},
        {"dem", dem ? nlohmann::json(fs::absolute(dem_path).string()) : nlohmann::json(nullptr)},
        {"model", fs::absolute(model_path).string()},
        {"frames", frames},
        {"fused", fused_eval.json},
        {"online", online_eval.json},
        {"odometry", odometry_eval.json},
        {"odometry_to_fused_horizontal_rmse_ratio", improvementRatio(odometry_eval, fused_eval)},
        {"odometry_to_online_horizontal_rmse_ratio", improvementRatio(odometry_eval, online_eval)},
        {"fixes", fixesToJson(results)},
        {"fix_refinement", fixRefinementToJson(results, truth)},
        {"fix_error_correlation", fixErrorCorrelationToJson(results, truth)},
        {"fix_error_model",
         {{"echo_slope_xy", config.localization.fix_errors.echo_slope_xy},
          {"echo_slope_yaw", config.localization.fix_errors.echo_slope_yaw},
          {"covariance_inflation", config.localization.fix_errors.covariance_inflation}}},
        {"online_consistency", onlineConsistencyToJson(results, truth)},
        {"odometry_consistency", odometryConsistencyToJson(results, truth)},
        {"relocalization", relocalizationToJson(results, truth, config.relocalization)},
        {"gaps", gapsToJson(results)},
        {"gravity", gravityToJson(results, &truth)},
        {"odometry_check", odometryCheckToJson(results, &truth)},
        {"height", heightToJson(results, &truth, config.elevation.body_height_m)},
        {"timings", timingsToJson(results, wall)},
        {"initial_fix",
         {{"error_x_m", config.initial_fix.error_x_m},
          {"error_y_m", config.initial_fix.error_y_m},
          {"error_yaw_deg", config.initial_fix.error_yaw_deg}}},
        {"odometry_fault",
         {{"first_frame", config.odometry_fault.first_frame},
          {"frames", config.odometry_fault.frames},
          {"along_m", config.odometry_fault.along_m}}}};
    writeFileAtomically(staging / "metrics.json", metrics.dump(2) + "\n");
    writeG2o(fusion.smoother().window().driveGraph(), (staging / "graph.g2o").string());

    std::vector<Eigen::Vector2d> accepted_fixes, rejected_fixes, searches, lookalikes, overrules,
        losses, recoveries, reanchors;
    for (const FusionFrame& f : results) {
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
    writeTrajectoriesOverMap(
        staging / "plots" / "trajectory_map.png", map,
        {{"ground truth", planar(truth), cv::Scalar(80, 220, 80), 3},
         {"LiDAR odometry", planar(odometry), cv::Scalar(60, 60, 230), 2},
         {"fused (odometry + PIDLoc)", planar(fused), cv::Scalar(250, 180, 40), 2}},
        {{"PIDLoc fix, accepted", accepted_fixes, cv::Scalar(0, 255, 255)},
         {"PIDLoc fix, rejected", rejected_fixes, cv::Scalar(255, 0, 255)},
         {"relocalization search", searches, cv::Scalar(255, 255, 255)},
         {"search set aside (look-alike)", lookalikes, cv::Scalar(0, 140, 255)},
         {"window overruled by the grid", overrules, cv::Scalar(255, 0, 0)},
         {"lock lost", losses, cv::Scalar(0, 0, 255)},
         {"relocalized", recoveries, cv::Scalar(0, 160, 0)},
         {"re-anchored by agreeing fixes", reanchors, cv::Scalar(160, 0, 160)}},
        sequence->path().filename().string());
    const std::vector<double> distance = eval::travelledDistances(truth);
    eval::writeErrorOverDistancePlot(
        staging / "plots" / "ape_over_distance.png",
        {{"LiDAR odometry", distance, odometry_eval.horizontal_m},
         {"online (causal)", distance, online_eval.horizontal_m},
         {"fused", distance, fused_eval.horizontal_m}},
        "horizontal position error, " + sequence->path().filename().string(), "horizontal APE (m)");
    eval::writeErrorOverDistancePlot(
        staging / "plots" / "height_over_distance.png",
        {{"LiDAR odometry", distance, odometry_eval.height_m},
         {dem ? "fused (with the DEM)" : "fused (no DEM: odometry's height)", distance,
          fused_eval.height_m}},
        "height error, " + sequence->path().filename().string(), "|z error| (m)");
    // Roll and pitch together: the angle between the estimated and the true up direction.
    eval::writeErrorOverDistancePlot(
        staging / "plots" / "tilt_over_distance.png",
        {{"LiDAR odometry", distance, odometry_eval.tilt_deg},
         {"fused (with gravity)", distance, fused_eval.tilt_deg}},
        "roll and pitch: angle to the true up direction, " + sequence->path().filename().string(),
        "tilt error (deg)");
    summary = fmt::format(
        "run: {} frames in {:.1f} s ({:.1f} Hz); fixes {} accepted of {} attempted\n"
        "  horizontal ATE RMSE fused {:.3f} m, odometry only {:.3f} m (ratio {:.1f})\n"
        "  results in {} (metrics.json, fused.txt, plots/trajectory_map.png)\n",
        frames, wall, wall > 0 ? frames / wall : 0.0, accepted, attempted,
        fused_eval.horizontal_rmse, odometry_eval.horizontal_rmse,
        fused_eval.horizontal_rmse > 0 ? odometry_eval.horizontal_rmse / fused_eval.horizontal_rmse
                                       : 0.0,
        out.string());
  });
  std::fputs(summary.c_str(), stdout);
}
}  // namespace

CLI::App* registerRun(CLI::App& program) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* command = program.add_subcommand(
      "run", "The main job: LiDAR odometry fused with PIDLoc satellite fixes over a drive");
  command->add_option("--sequence", options->sequence, "KITTI raw drive (real or simulated)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--out", options->out, "output folder (new or empty)")->required();
  command->add_option("--config", options->config, "YAML configuration (configs/run.yaml)")
      ->check(CLI::ExistingFile);
  command->add_option("--map", options->map,
                      "satellite GeoTIFF (default: <root>/satellite/<drive>.tif)");
  command
      ->add_option("--dem", options->dem,
                   "terrain model GeoTIFF for the height factor (default: "
                   "<root>/satellite/<drive>_dem.tif when it exists)")
      ->check(CLI::ExistingFile);
  command->add_option("--model", options->model,
                      "PIDLoc checkpoint with a covariance head (default: the shipped tracker)");
  command->add_option("--max-frames", options->max_frames, "process only the first N frames");
  command->add_flag("--quiet", options->quiet, "no progress bar");
  command->callback([options] { runRun(*options); });
  return command;
}

}  // namespace pidloc::apps
