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
// The folder is written under DIR.partial<pid> and renamed when complete. SIGINT or SIGTERM stop
// the run at the end of the frame it is in; the frames done are written all the same, with
// metrics.json's "complete": false and "last_frame", and the program then exits non-zero.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/count_validator.h"
#include "apps/subcommands.h"
#include "pidloc/io/atomic_file.h"
#include "pidloc/io/config_reader.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/io/progress_bar.h"
#include "pidloc/pipeline/cross_view_fusion.h"
#include "pidloc/pipeline/run_output.h"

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

FusionConfig loadConfig(const fs::path& path) {
  if (path.empty()) return {};
  ConfigFile file = ConfigFile::load(path);
  const FusionConfig config = readFusionConfig(file.root());
  file.finish();
  return config;
}

// Everything a run reads before its first frame: the drive, the map, the terrain model and the
// models, each checked.
struct RunInputs {
  std::unique_ptr<Sequence> sequence;
  fs::path map_path, dem_path;
  std::optional<SatelliteMap> map;
  std::optional<ElevationMap> dem;
  std::optional<PidlocLocalizer> tracker, wide;
};

RunInputs openInputs(const RunOptions& options, FusionConfig* config) {
  RunInputs in;
  in.sequence = Sequence::open(options.sequence);
  if (!in.sequence->oxts()) {
    throw DataError(options.sequence.string(), "",
                    "a KITTI raw drive with oxts/ (the start pose and the ground truth)");
  }
  in.map_path = options.map.empty() ? defaultMap(options.sequence) : options.map;
  if (!fs::exists(in.map_path)) {
    throw DataError(in.map_path.string(), "", "the drive's satellite GeoTIFF (give --map)",
                    "no such file");
  }
  in.map = SatelliteMap::open(in.map_path);
  if (!in.map->origin()) {
    throw DataError(in.map_path.string(), "metadata PIDLOC_ORIGIN_LAT/LON/ALT",
                    "the map frame's geodetic origin (as `pidloc simulate` writes it)");
  }
  in.dem_path = options.dem;
  if (const fs::path beside = defaultDem(options.sequence);
      in.dem_path.empty() && fs::exists(beside)) {
    in.dem_path = beside;
  }
  if (!config->elevation.enabled) in.dem_path.clear();
  if (!in.dem_path.empty()) in.dem = ElevationMap::open(in.dem_path);
  if (!options.model.empty()) config->localization.model = options.model.string();
  if (config->localization.model.empty()) config->localization.model = PIDLOC_DEFAULT_MODEL;
  in.tracker = PidlocLocalizer::load(config->localization.model);
  if (config->relocalization.enabled) {
    if (config->relocalization.model.empty())
      config->relocalization.model = PIDLOC_DEFAULT_RELOCALIZATION_MODEL;
    in.wide = PidlocLocalizer::load(config->relocalization.model);
  }
  setPidlocThreads(config->localization.threads);
  return in;
}

// The drive's OXTS (IMU = vehicle) poses in the satellite map's frame, the first `frames`.
std::vector<Pose3> groundTruth(const Sequence& sequence, const SatelliteMap& map,
                               std::size_t frames) {
  const LocalEnuFrame enu(*map.origin());
  std::vector<Pose3> truth;
  for (const OxtsPacket& packet : *sequence.oxts()) truth.push_back(enu.poseOf(packet));
  truth.resize(frames);
  return truth;
}

// SIGINT and SIGTERM ask the run to stop at the end of the frame it is in: the frames done are
// then written as a run of their own (metrics.json says "complete": false), rather than lost.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void requestStop(int signal) {
  g_stop_signal = signal;
}

class StopOnSignals {
 public:
  StopOnSignals()
      : interrupt_(std::signal(SIGINT, requestStop)),
        terminate_(std::signal(SIGTERM, requestStop)) {
    g_stop_signal = 0;
  }
  ~StopOnSignals() {
    std::signal(SIGINT, interrupt_);
    std::signal(SIGTERM, terminate_);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  int signal() const { return g_stop_signal; }  // 0 while none came

 private:
  void (*interrupt_)(int);
  void (*terminate_)(int);
};

// Steps the fusion through `frames` frames, logging warnings and lock events, with a progress
// bar that shows the fixes and the online error; stops early when `stop` has seen a signal.
std::vector<FusionFrame> runFrames(CrossViewFusion& fusion, const std::vector<Pose3>& truth,
                                   bool quiet, const StopOnSignals& stop) {
  std::vector<FusionFrame> results;
  std::optional<ProgressBar> bar;
  if (!quiet) bar.emplace("run", truth.size(), "frames");
  std::size_t accepted = 0, attempted = 0;
  for (std::size_t i = 0; i < truth.size() && !stop.signal(); ++i) {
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
  return results;
}

// What the frames done leave for the report: the smoothed trajectory, the drive's graph and
// where everything came from.
void finishRun(const RunOptions& options, const RunInputs& in, const CrossViewFusion& fusion,
               FinishedRun* run) {
  run->truth.resize(run->frames.size());
  run->fused = fusion.smoothedTrajectory();
  run->drive_graph = fusion.smoother().window().driveGraph();
  run->stamps = in.sequence->times();
  run->sequence = options.sequence;
  run->map = in.map_path;
  run->dem = in.dem_path;
  run->model = run->config.localization.model;
  run->drive_name = in.sequence->path().filename().string();
}

void runRun(const RunOptions& options) {
  const StopOnSignals stop;
  FinishedRun run;
  run.config = loadConfig(options.config);
  requireNewOrEmptyFolder(options.out);
  const RunInputs in = openInputs(options, &run.config);
  const std::size_t frames = options.max_frames > 0
                                 ? std::min(options.max_frames, in.sequence->size())
                                 : in.sequence->size();
  run.truth = groundTruth(*in.sequence, *in.map, frames);
  std::optional<Vector6d> twist;
  if (run.config.initial_fix.use_velocity) twist = twistOf(in.sequence->oxts()->front());
  CrossViewFusion fusion(run.config, *in.sequence, *in.map, *in.tracker,
                         initialFixPose(run.truth.front(), run.config.initial_fix), twist,
                         in.dem ? &*in.dem : nullptr, in.wide ? &*in.wide : nullptr);
  const auto start = std::chrono::steady_clock::now();
  run.frames = runFrames(fusion, run.truth, options.quiet, stop);
  run.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (run.frames.empty()) {
    throw std::runtime_error(
        fmt::format("stopped by signal {} before the first frame; nothing written", stop.signal()));
  }
  run.complete = run.frames.size() == frames;
  finishRun(options, in, fusion, &run);
  const fs::path out = fs::absolute(options.out).lexically_normal();
  std::string summary;  // printed once the folder is in place
  writeFolderAtomically(
      out, [&](const fs::path& staging) { summary = writeRunFolder(run, *in.map, staging, out); });
  std::fputs(summary.c_str(), stdout);
  if (!run.complete) {
    throw std::runtime_error(fmt::format(
        "stopped by signal {} after frame {} of {}; {} holds the frames done (metrics.json: "
        "\"complete\": false)",
        stop.signal(), run.frames.back().index, frames, out.string()));
  }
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
  command->add_option("--max-frames", options->max_frames, "process only the first N frames")
      ->check(wholeNumber());
  command->add_flag("--quiet", options->quiet, "no progress bar");
  command->callback([options] { runRun(*options); });
  return command;
}

}  // namespace pidloc::apps
