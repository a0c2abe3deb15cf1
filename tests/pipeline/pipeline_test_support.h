#pragma once
// One small simulated drive and one small PIDLoc model with a covariance head: the pipeline
// tests read them, and copy them when they need to break something.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/sim/simulator.h"

namespace pidloc::testing {

struct PipelineFixtureData {
  std::filesystem::path root;   // simulate's output folder
  std::filesystem::path drive;  // root/raw_data/<date>/<drive>
  std::filesystem::path map;    // root/satellite/<drive>.tif
  std::filesystem::path dem;    // root/satellite/<drive>_dem.tif
  std::filesystem::path model;  // untrained, tiny, with a covariance head
};

// Made once per build, not per test process (ctest runs every test in a process of its own):
// under the build folder, written to a staging folder and renamed, so parallel tests that race
// to make it both end with a complete copy. Delete build/test_data to remake it.
inline const PipelineFixtureData& pipelineData() {
  static const PipelineFixtureData data = [] {
    namespace fs = std::filesystem;
    const fs::path root = fs::path(PIDLOC_BINARY_DIR) / "test_data" / "pipeline_fixture_v2";
    const std::string date = "2026_01_01", drive = "2026_01_01_drive_0001_sync";
    PipelineFixtureData d;
    d.root = root;
    d.drive = root / "data" / "raw_data" / date / drive;
    d.map = root / "data" / "satellite" / (drive + ".tif");
    d.dem = root / "data" / "satellite" / (drive + "_dem.tif");
    d.model = root / "model.pt";
    if (fs::exists(root / "complete")) return d;

    const fs::path staging = root.string() + ".partial" + std::to_string(::getpid());
    fs::remove_all(staging);
    fs::create_directories(staging);
    sim::SimulationConfig c;
    c.frames = 40;
    c.seed = 3;
    c.date = date;
    c.image_size = cv::Size(621, 188);  // half KITTI size keeps the test quick
    c.lidar.azimuth_steps = 1000;
    c.ground.margin = 60.0;
    const fs::path shared = PIDLOC_SHARED_DATA;
    const sim::SimulationSummary summary = sim::simulate(
        readTrajectory(shared / "kitti_odometry_gt" / "poses" / "00.txt"),
        readTimes(shared / "kitti_odometry_gt" / "times" / "00.txt"), c, staging / "data");
    EXPECT_EQ(summary.drives.at(0), drive);
    PidlocLocalizer(loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_track.yaml"))
        .save(staging / "model.pt");
    std::ofstream(staging / "complete") << "done\n";
    std::error_code ec;
    fs::rename(staging, root, ec);  // fails when another process was first: use its copy
    if (ec) fs::remove_all(staging, ec);
    return d;
  }();
  return data;
}

}  // namespace pidloc::testing
