// `pidloc run --initial-pose`: a start given by the user instead of the drive's OXTS, on a KITTI
// raw drive and on the KITTI odometry sequence made of the same scans and images (no OXTS, no
// ground truth). Both write the vehicle (IMU) frame: their odometry agrees pose for pose.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/sequence.h"
#include "pidloc/io/text.h"
#include "pidloc/io/trajectory.h"
#include "tests/pipeline/pipeline_test_support.h"
#include "tests/support/odometry_layout.h"
#include "tests/support/run_program.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::pipelineData;
using testing::runPidloc;
using testing::ScratchDir;

// The fixture's first OXTS pose, moved 2 m north and turned by 1 degree: LAT,LON,YAW.
std::string givenStart() {
  const OxtsPacket first = Sequence::open(pipelineData().drive)->oxts()->front();
  const double north_degrees = 2.0 / 6371000.0 * 180.0 / M_PI;
  return fmt::format("{:.10f},{:.10f},{:.6f}", first.lat + north_degrees, first.lon,
                     first.yaw * 180.0 / M_PI + 1.0);
}

TEST(RunWithAGivenStart, AnOdometrySequenceRunsInTheVehicleFrameOfItsRawDrive) {
  ScratchDir dir;
  const fs::path sequence = testing::odometrySequenceOf(pipelineData().drive, dir.path(), true);
  const std::string common = " --quiet --model " + pipelineData().model.string() + " --map " +
                             pipelineData().map.string() + " --dem " + pipelineData().dem.string() +
                             " --initial-pose " + givenStart();
  // The raw drive without its accelerometers, which the sequence does not have: the same inputs.
  std::ofstream(dir / "no_imu.yaml") << "gravity:\n  enabled: false\n"
                                     << "odometry_check:\n  enabled: false\n";
  auto raw = runPidloc("run --sequence " + pipelineData().drive.string() + common + " --config " +
                       (dir / "no_imu.yaml").string() + " --out " + (dir / "raw").string());
  ASSERT_EQ(raw.status, 0) << raw.output;
  auto odometry = runPidloc("run --sequence " + sequence.string() + common + " --out " +
                            (dir / "odometry").string());
  ASSERT_EQ(odometry.status, 0) << odometry.output;
  EXPECT_NE(odometry.output.find("no ground truth"), std::string::npos) << odometry.output;
  EXPECT_NE(odometry.output.find("gravity and the odometry check are off"), std::string::npos);

  // The start is the given one, on the raw drive as on the sequence.
  const LocalEnuFrame enu(*SatelliteMap::open(pipelineData().map).origin());
  const Pose3 truth = enu.poseOf(Sequence::open(pipelineData().drive)->oxts()->front());
  const Trajectory raw_odometry = readTrajectory(dir / "raw" / "odometry.txt");
  const Trajectory sequence_odometry = readTrajectory(dir / "odometry" / "odometry.txt");
  const Eigen::Vector3d offset = raw_odometry.poses[0].translation() - truth.translation();
  EXPECT_NEAR(offset.x(), 0.0, 0.01);
  EXPECT_NEAR(offset.y(), 2.0, 0.01);
  EXPECT_NEAR(offset.z(), 0.0, 0.3);  // on the DEM at the vehicle's height
  // One pose convention for both layouts: the same scans give the same vehicle poses.
  ASSERT_EQ(sequence_odometry.size(), raw_odometry.size());
  for (std::size_t i = 0; i < raw_odometry.size(); ++i) {
    EXPECT_LT(
        (sequence_odometry.poses[i].translation() - raw_odometry.poses[i].translation()).norm(),
        1e-3)
        << i;
  }

  const nlohmann::json m = nlohmann::json::parse(readTextFile(dir / "odometry" / "metrics.json"));
  EXPECT_FALSE(m["ground_truth"].get<bool>());
  EXPECT_TRUE(m["fused"].is_null());
  EXPECT_TRUE(m["online_consistency"].is_null());
  EXPECT_GT(m["fixes"]["attempted"].get<int>(), 0);
  EXPECT_FALSE(fs::exists(dir / "odometry" / "ground_truth.txt"));
  EXPECT_EQ(readTrajectory(dir / "odometry" / "fused.txt").size(), 40u);
  EXPECT_TRUE(fs::exists(dir / "odometry" / "plots" / "trajectory_map.png"));
  const nlohmann::json r = nlohmann::json::parse(readTextFile(dir / "raw" / "metrics.json"));
  EXPECT_TRUE(r["ground_truth"].get<bool>());
  EXPECT_FALSE(r["fused"].is_null());
}

TEST(RunWithAGivenStart, WithoutOxtsOrAStartTheRunIsRefused) {
  ScratchDir dir;
  const fs::path sequence = testing::odometrySequenceOf(pipelineData().drive, dir.path(), false);
  const std::string common = "run --quiet --sequence " + sequence.string() + " --model " +
                             pipelineData().model.string() + " --map " +
                             pipelineData().map.string();
  auto r = runPidloc(common + " --out " + (dir / "a").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--initial-pose"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a"));
  r = runPidloc(common + " --initial-pose 95,8.4,0 --out " + (dir / "b").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("latitude"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b"));
}

}  // namespace
}  // namespace pidloc
