// pidloc odometry: LiDAR-only odometry over a sequence (KITTI raw drive, KITTI odometry
// sequence or simulated drive).
//
//   pidloc odometry --sequence DIR --out TRAJ.txt [--format kitti|tum] [--frame lidar|camera0]
//                   [--covariances FILE] [--config FILE] [--threads N]
//
// The trajectory holds one pose per scan relative to the first, of one body in every layout: the
// LiDAR (Velodyne: x forward, y left, z up), or with --frame camera0 the rectified camera 0 (x
// right, y down, z forward), the body of the odometry benchmark's poses/XX.txt, so that
// `traj-eval --gt poses/XX.txt` takes it directly. The covariance file (LiDAR frame) is described
// in frontend/odometry/odometry_output.h.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <future>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/count_validator.h"
#include "apps/subcommands.h"
#include "pidloc/frontend/odometry/lidar_odometry.h"
#include "pidloc/frontend/odometry/odometry_config.h"
#include "pidloc/frontend/odometry/odometry_output.h"
#include "pidloc/io/config_reader.h"
#include "pidloc/io/progress_bar.h"
#include "pidloc/io/sequence.h"
#include "pidloc/io/trajectory.h"

namespace pidloc::apps {
namespace {

struct OdometryOptions {
  std::string sequence;
  std::string out;
  std::string format = "kitti";
  std::string frame = "lidar";
  std::string covariances;
  std::string config;
  int threads = -1;  // -1: as the configuration says
  bool quiet = false;
};

void runOdometry(const OdometryOptions& options) {
  odometry::LidarOdometryConfig config;
  if (!options.config.empty()) {
    ConfigFile file = ConfigFile::load(options.config);
    config = odometry::readOdometryConfig(file.root().section("odometry"));
    file.finish();
  }
  if (options.threads >= 0) config.registration.max_threads = options.threads;

  const std::unique_ptr<Sequence> sequence = Sequence::open(options.sequence);
  odometry::LidarOdometry lidar_odometry(config);
  std::vector<odometry::OdometryFrame> frames;
  frames.reserve(sequence->size());
  Trajectory trajectory;

  std::optional<ProgressBar> bar;
  if (!options.quiet) bar.emplace("odometry", sequence->size(), "frames");
  const auto start = std::chrono::steady_clock::now();
  // Reading and parsing a 2 MB scan takes about as long as registering one: read the next scan
  // on another thread while this one registers.
  std::future<PointCloud> next;
  if (sequence->size() > 0)
    next = std::async(std::launch::async, [&] { return sequence->scan(0); });
  for (std::size_t i = 0; i < sequence->size(); ++i) {
    const PointCloud scan = next.get();  // rethrows a read error of scan i
    if (i + 1 < sequence->size()) {
      next = std::async(std::launch::async, [&, i] { return sequence->scan(i + 1); });
    }
    frames.push_back(lidar_odometry.registerFrame(scan, sequence->time(i)));
    const Pose3 body =
        options.frame == "camera0" ? sequence->camera0FromLidar() : Pose3::Identity();
    trajectory.poses.push_back(body * frames.back().pose * body.inverse());
    trajectory.stamps.push_back(sequence->time(i));
    if (bar) bar->advance();
  }
  if (bar) bar->finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  writeTrajectory(options.out, trajectory, *parseTrajectoryFormat(options.format));
  if (!options.covariances.empty()) odometry::writeCovariances(options.covariances, frames);

  std::size_t failed = 0, degenerate = 0;
  for (const odometry::OdometryFrame& frame : frames) {
    failed += frame.failed();
    degenerate += frame.degenerate();
    if (frame.failed() || frame.degenerate()) {
      std::cerr << "frame " << frame.index << ": " << (frame.failed() ? "failed" : "degenerate")
                << " (" << frame.reason << ")\n";
    }
  }
  std::printf(
      "odometry: %zu frames in %.2f s (%.1f Hz mean, reading included), %zu failed, "
      "%zu degenerate; trajectory written to %s\n",
      frames.size(), seconds, seconds > 0 ? frames.size() / seconds : 0.0, failed, degenerate,
      options.out.c_str());
}

}  // namespace

CLI::App* registerOdometry(CLI::App& program) {
  auto options = std::make_shared<OdometryOptions>();
  CLI::App* command = program.add_subcommand(
      "odometry",
      "LiDAR-only odometry (KISS-ICP family); writes the trajectory of the LiDAR, in every "
      "layout (or of camera 0 with --frame camera0)");
  command->add_option("--sequence", options->sequence, "KITTI raw drive or odometry sequence")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--out", options->out, "trajectory file to write")->required();
  command->add_option("--format", options->format, "trajectory format")
      ->check(CLI::IsMember({"kitti", "tum"}));
  command
      ->add_option("--frame", options->frame,
                   "lidar: the Velodyne's poses (default, every layout) | camera0: the rectified "
                   "camera 0's, as the KITTI odometry benchmark's poses/XX.txt")
      ->check(CLI::IsMember({"lidar", "camera0"}));
  command->add_option("--covariances", options->covariances,
                      "also write per-frame flags and motion covariances (21 upper-triangular)");
  command->add_option("--config", options->config, "YAML configuration (configs/odometry.yaml)")
      ->check(CLI::ExistingFile);
  command->add_option("--threads", options->threads, "ICP threads: 0 all cores, 1 serial")
      ->check(wholeNumber(0, 1024));
  command->add_flag("--quiet", options->quiet, "no progress bar");
  command->callback([options] { runOdometry(*options); });
  return command;
}

}  // namespace pidloc::apps
