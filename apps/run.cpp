// pidloc run: the main job. LiDAR odometry on every scan, PIDLoc against the satellite map
// every few metres, fused in the sliding-window smoother; no GNSS after one coarse fix at the
// start (pipeline/cross_view_fusion.h).
//
//   pidloc run --sequence DRIVE --out DIR [--config FILE] [--map RASTER] [--dem RASTER]
//              [--initial-pose LAT,LON,YAW [--initial-sigma XY_M,YAW_DEG]] [--model M]
//              [--max-frames N] [--quiet]
//
// DRIVE is a KITTI raw drive (real or simulated) or, with --initial-pose, a KITTI odometry
// sequence. The start is the drive's first OXTS pose with the configured initial_fix error, or
// the given one (level, from rest). A drive without OXTS has no accelerometers (gravity and the
// odometry check are off) and no ground truth (metrics.json's error keys are null). Poses are of
// the vehicle (IMU) frame in both layouts: an odometry sequence, which calibrates no IMU, is
// given KITTI's raw calibration (io/sequence.h).
//
// The satellite map defaults to the simulator's place for it (<root>/satellite/<drive>.tif for
// <root>/raw_data/<date>/<drive>), the terrain model to <root>/satellite/<drive>_dem.tif when
// that exists (without one, height is the odometry's); the model to the shipped tracker. Maps
// and DEMs may be any raster GDAL reads, in any CRS: one that is not in pidloc's map frame is
// warped into the frame at the drive's start (io/map_frame.h). DIR (new or empty) gets, all poses
// being the vehicle (IMU) in the map frame:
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
//                                  height, gaps, timings, map_frame (how the map and DEM were
//                                  brought into the map frame)
//   plots/trajectory_map.png       ground truth, odometry, fused over the satellite map
//   plots/ape_over_distance.png    horizontal position error against distance travelled
//   plots/height_over_distance.png height error against distance travelled
//   plots/tilt_over_distance.png   roll and pitch error against distance travelled
// The folder is written under DIR.partial<pid> and renamed when complete; online.tum and
// odometry.tum are streamed there frame by frame, so that a run that dies keeps its causal
// trajectory in DIR.partial<pid> (the next run into DIR removes it). SIGINT or SIGTERM stop the
// run at the end of the frame it is in; the frames done are written all the same, with
// metrics.json's "complete": false and "last_frame", and the program then exits non-zero.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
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
#include "pidloc/io/process_memory.h"
#include "pidloc/io/progress_bar.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/pipeline/cross_view_fusion.h"
#include "pidloc/pipeline/run_output.h"

namespace pidloc::apps {
namespace {
namespace fs = std::filesystem;

struct RunOptions {
  fs::path sequence, out, config, map, dem, model;
  std::vector<double> initial_pose;   // LAT,LON,YAW_DEG; empty: from the drive's OXTS
  std::vector<double> initial_sigma;  // XY_M,YAW_DEG; empty: initial_fix.sigma_*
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

// The start a user gives (--initial-pose): where, and which way, without the drive's OXTS.
struct GivenStart {
  double lat = 0.0, lon = 0.0, yaw_deg = 0.0;
};
std::optional<GivenStart> givenStart(const RunOptions& options) {
  if (options.initial_pose.empty()) return std::nullopt;
  const GivenStart start{options.initial_pose[0], options.initial_pose[1], options.initial_pose[2]};
  if (std::abs(start.lat) > 90.0 || std::abs(start.lon) > 180.0) {
    throw std::invalid_argument(
        fmt::format("--initial-pose: expected a latitude in [-90, 90] and a longitude in "
                    "[-180, 180] degrees, found {}, {}",
                    start.lat, start.lon));
  }
  return start;
}

// What the drive lacks without OXTS, or with a start of its own, is switched off and said: the
// accelerometers (gravity, the odometry check) and the INS's velocity.
void fitConfigToDrive(const Sequence& sequence, const std::optional<GivenStart>& start,
                      FusionConfig* config) {
  if (!sequence.oxts()) {
    if (!start) {
      throw DataError(
          sequence.path().string(), "",
          "a start: the drive's oxts/ (a KITTI raw drive) or --initial-pose LAT,LON,YAW",
          "a " + sequence.layout() + " layout without OXTS");
    }
    if (config->gravity.enabled || config->odometry_check.enabled) {
      spdlog::info("{}: no accelerometers (no OXTS): gravity and the odometry check are off",
                   sequence.path().string());
    }
    config->gravity.enabled = false;
    config->odometry_check.enabled = false;
  }
  if (start && config->initial_fix.use_velocity) {
    spdlog::info("--initial-pose: the odometry starts from rest, not from the INS's velocity");
    config->initial_fix.use_velocity = false;
  }
}

RunInputs openInputs(const RunOptions& options, FusionConfig* config) {
  RunInputs in;
  in.sequence = Sequence::open(options.sequence, options.max_frames);
  const std::optional<GivenStart> start = givenStart(options);
  fitConfigToDrive(*in.sequence, start, config);
  if (options.initial_sigma.size() == 2) {
    config->initial_fix.sigma_xy_m = options.initial_sigma[0];
    config->initial_fix.sigma_yaw_deg = options.initial_sigma[1];
  }
  if (!options.model.empty()) config->localization.model = options.model.string();
  if (config->localization.model.empty()) config->localization.model = PIDLOC_DEFAULT_MODEL;
  in.tracker = PidlocLocalizer::load(config->localization.model);
  if (config->relocalization.enabled) {
    if (config->relocalization.model.empty())
      config->relocalization.model = PIDLOC_DEFAULT_RELOCALIZATION_MODEL;
    in.wide = PidlocLocalizer::load(config->relocalization.model);
  }
  setPidlocThreads(config->localization.threads);

  // Any raster in any CRS: one without pidloc's frame is warped into the frame at the drive's
  // start (the given one, else the first OXTS packet), at the tracker's pixel size; the DEM
  // follows the map's frame.
  in.map_path = options.map.empty() ? defaultMap(options.sequence) : options.map;
  if (!fs::exists(in.map_path)) {
    throw DataError(in.map_path.string(), "", "the drive's satellite orthophoto (give --map)",
                    "no such file");
  }
  GeodeticPoint origin;
  if (start) {
    origin = {start->lat, start->lon, 0.0};
  } else {
    const OxtsPacket& first = in.sequence->oxts()->front();
    origin = {first.lat, first.lon, first.alt};
  }
  in.map = SatelliteMap::open(
      in.map_path, MapFrameRequest{origin, in.tracker->config().data.tile_metres_per_pixel});
  if (in.map->provenance() != "native") {
    spdlog::info("map {}: {}", in.map_path.string(), in.map->provenance());
  }
  in.dem_path = options.dem;
  if (const fs::path beside = defaultDem(options.sequence);
      in.dem_path.empty() && fs::exists(beside)) {
    in.dem_path = beside;
  }
  if (!config->elevation.enabled) in.dem_path.clear();
  if (!in.dem_path.empty()) {
    in.dem = ElevationMap::open(in.dem_path, MapFrameRequest{*in.map->origin(), 0.0},
                                config->elevation.height_offset_m);
    if (in.dem->provenance() != "native" || config->elevation.height_offset_m != 0.0) {
      spdlog::info("DEM {}: {}; {}", in.dem_path.string(), in.dem->provenance(),
                   in.dem->heightReference());
    }
  }
  return in;
}

// Refuses, before the first frame, a map that does not hold the drive's start: the tracker's
// tile around the initial fix must lie inside it.
void requireMapHoldsStart(const SatelliteMap& map, const Pose3& start, int tile_size) {
  const Eigen::Vector2d at = start.translation().head<2>();
  if (map.covers(at, tile_size, tile_size)) return;
  const Eigen::Vector2d br = map.bottomRight();
  throw DataError(
      map.path().string(), "extent",
      fmt::format("a map holding the drive's start ({:.1f}, {:.1f}) m with a {} px tile around it",
                  at.x(), at.y(), tile_size),
      fmt::format("east [{:.1f}, {:.1f}] m, north [{:.1f}, {:.1f}] m in the map frame",
                  map.topLeft().x(), br.x(), br.y(), map.topLeft().y()));
}

// The drive's OXTS (IMU = vehicle) poses in the satellite map's frame, the first `frames`; none
// for a drive without OXTS.
std::vector<Pose3> groundTruth(const Sequence& sequence, const SatelliteMap& map,
                               std::size_t frames) {
  if (!sequence.oxts()) return {};
  const LocalEnuFrame enu(*map.origin());
  std::vector<Pose3> truth;
  for (const OxtsPacket& packet : *sequence.oxts()) truth.push_back(enu.poseOf(packet));
  truth.resize(frames);
  return truth;
}

// The vehicle's pose at the start, in the map frame. A given start is level (roll and pitch 0,
// yaw counter-clockwise from East at that place), on the DEM at the vehicle's height above it
// when the run has one, else at the map origin's height. Otherwise the first true pose with the
// configured error (initial_fix), as the simulator's and the KITTI figures are measured.
Pose3 startPose(const std::optional<GivenStart>& given, const RunInputs& in,
                const std::vector<Pose3>& truth, const FusionConfig& config) {
  if (!given) return initialFixPose(truth.front(), config.initial_fix);
  const LocalEnuFrame enu(*in.map->origin());
  OxtsPacket packet;
  packet.lat = given->lat;
  packet.lon = given->lon;
  packet.alt = in.map->origin()->alt;
  packet.yaw = given->yaw_deg * M_PI / 180.0;
  Pose3 pose = enu.poseOf(packet);
  if (in.dem) {
    if (const auto ground = in.dem->heightAt(pose.translation().head<2>())) {
      pose.translation().z() = *ground + config.elevation.body_height_m;
    }
  }
  return pose;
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

// What is kept as the run goes: the causal trajectories, written into the staging folder frame
// by frame so that a process that dies keeps them there (the finished run rewrites them whole),
// and the process's resident memory every kMemoryEvery frames, to show that it does not grow
// with the drive beyond the outputs.
class LiveRecord {
 public:
  explicit LiveRecord(const fs::path& folder)
      : online_(folder / "online.tum", TrajectoryFormat::kTum),
        odometry_(folder / "odometry.tum", TrajectoryFormat::kTum) {}
  void add(const FusionFrame& f, double time) {
    online_.append(f.online_pose, time);
    odometry_.append(f.odometry_pose, time);
    if ((f.index + 1) % kMemoryEvery == 0 || f.index == 0) {
      if (const auto mb = pidloc::residentMegabytes()) resident_mb_.push_back({f.index, *mb});
    }
  }
  const std::vector<std::pair<std::size_t, double>>& memory() const { return resident_mb_; }

 private:
  static constexpr std::size_t kMemoryEvery = 500;
  TrajectoryStream online_, odometry_;
  std::vector<std::pair<std::size_t, double>> resident_mb_;  // (frame, MiB)
};

// Steps the fusion through `frames` frames of `sequence`, keeping each in `live` and logging
// warnings and lock events, with a progress bar that shows the fixes and, against `truth` when
// there is one, the online error; stops early when `stop` has seen a signal.
std::vector<FusionFrame> runFrames(CrossViewFusion& fusion, const Sequence& sequence,
                                   std::size_t frames, const std::vector<Pose3>& truth, bool quiet,
                                   const StopOnSignals& stop, LiveRecord* live) {
  std::vector<FusionFrame> results;
  std::optional<ProgressBar> bar;
  if (!quiet) bar.emplace("run", frames, "frames");
  std::size_t accepted = 0, attempted = 0;
  for (std::size_t i = 0; i < frames && !stop.signal(); ++i) {
    results.push_back(fusion.step());
    const FusionFrame& f = results.back();
    live->add(f, sequence.time(i));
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
      std::string status = fmt::format("fixes {}/{}", accepted, attempted);
      if (i < truth.size()) {
        const double error =
            (f.online_pose.translation() - truth[i].translation()).head<2>().norm();
        status += fmt::format(" error {:.2f} m", error);
      }
      bar->setStatus(status);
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
  if (!run->truth.empty()) run->truth.resize(run->frames.size());
  run->fused = fusion.smoothedTrajectory();
  run->drive_graph = fusion.smoother().window().driveGraph();
  run->stamps = in.sequence->times();
  run->sequence = options.sequence;
  run->map = in.map_path;
  run->dem = in.dem_path;
  run->map_provenance = in.map->provenance();
  if (in.dem) {
    run->dem_provenance = in.dem->provenance();
    run->dem_heights = in.dem->heightReference();
  }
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
  const Pose3 initial_fix = startPose(givenStart(options), in, run.truth, run.config);
  requireMapHoldsStart(*in.map, initial_fix, in.tracker->config().data.tile_size);
  CrossViewFusion fusion(run.config, *in.sequence, *in.map, *in.tracker, initial_fix, twist,
                         in.dem ? &*in.dem : nullptr, in.wide ? &*in.wide : nullptr);
  const fs::path out = fs::absolute(options.out).lexically_normal();
  StagingFolder staging(out);
  LiveRecord live(staging.path());
  const auto start = std::chrono::steady_clock::now();
  run.frames = runFrames(fusion, *in.sequence, frames, run.truth, options.quiet, stop, &live);
  run.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (run.frames.empty()) {
    throw std::runtime_error(
        fmt::format("stopped by signal {} before the first frame; nothing written", stop.signal()));
  }
  run.complete = run.frames.size() == frames;
  finishRun(options, in, fusion, &run);
  run.resident_mb = live.memory();
  run.peak_resident_mb = peakResidentMegabytes();
  const std::string summary = writeRunFolder(run, *in.map, staging.path(), out);
  staging.commit();
  std::fputs(summary.c_str(), stdout);  // once the folder is in place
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
  command
      ->add_option("--sequence", options->sequence,
                   "KITTI raw drive (real or simulated), or KITTI odometry sequence with "
                   "--initial-pose; poses written are the vehicle's (IMU frame)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--out", options->out, "output folder (new or empty)")->required();
  command->add_option("--config", options->config, "YAML configuration (configs/run.yaml)")
      ->check(CLI::ExistingFile);
  command->add_option("--map", options->map,
                      "satellite orthophoto: any raster GDAL reads, in any CRS (default: "
                      "<root>/satellite/<drive>.tif)");
  command
      ->add_option("--dem", options->dem,
                   "terrain model for the height factor, any raster GDAL reads in any CRS "
                   "(default: <root>/satellite/<drive>_dem.tif when it exists)")
      ->check(CLI::ExistingFile);
  command->add_option("--model", options->model,
                      "PIDLoc checkpoint with a covariance head (default: the shipped tracker)");
  command
      ->add_option("--initial-pose", options->initial_pose,
                   "LAT,LON,YAW: the vehicle's start (degrees; yaw counter-clockwise from East), "
                   "instead of the drive's first OXTS pose; needed for a layout without OXTS "
                   "(KITTI odometry sequences)")
      ->expected(3)
      ->delimiter(',')
      ->check(CLI::Range(-360.0, 360.0));
  command
      ->add_option("--initial-sigma", options->initial_sigma,
                   "XY_M,YAW_DEG: 1 sigma of the start (default: initial_fix.sigma_xy_m and "
                   "sigma_yaw_deg)")
      ->expected(2)
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  command->add_option("--max-frames", options->max_frames, "process only the first N frames")
      ->check(wholeNumber());
  command->add_flag("--quiet", options->quiet, "no progress bar");
  command->callback([options] { runRun(*options); });
  return command;
}

}  // namespace pidloc::apps
