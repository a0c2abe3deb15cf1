// Runs the real `pidloc odometry` on a tiny KITTI odometry sequence made of the six real scans.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pidloc/frontend/odometry/odometry_output.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/sequence.h"
#include "pidloc/io/trajectory.h"
#include "tests/odometry/test_support.h"
#include "tests/support/odometry_layout.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

const fs::path kProgram = fs::path(PIDLOC_BINARY_DIR) / "bin" / "pidloc";
const fs::path kCalibration = fs::path(PIDLOC_SHARED_DATA) / "kitti_raw_sample" / "2011_09_26";

std::string readAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class OdometryCli : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = scratch_.path();
    sequence_ = folder_ / "sequences" / "00";
    fs::create_directories(sequence_ / "velodyne");
    std::ofstream times(sequence_ / "times.txt");
    for (int i = 0; i < 6; ++i) {
      fs::copy_file(odometry::testing::realScanPath(i),
                    sequence_ / "velodyne" / odometry::testing::realScanPath(i).filename());
      times << 0.1 * i << "\n";
    }
    // calib.txt from the real calibration of the raw drives of that day.
    testing::writeOdometryCalibrationOf(kCalibration, sequence_ / "calib.txt");
  }

  int run(const std::string& args) {
    const std::string command = kProgram.string() + " odometry " + args + " >" +
                                (folder_ / "stdout.txt").string() + " 2>" +
                                (folder_ / "stderr.txt").string();
    const int status = std::system(command.c_str());
    output_ = readAll(folder_ / "stdout.txt") + readAll(folder_ / "stderr.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  ScratchDir scratch_;
  fs::path folder_, sequence_;
  std::string output_;
};

TEST_F(OdometryCli, WritesOnePosePerScan) {
  ASSERT_TRUE(fs::exists(kProgram)) << kProgram;
  const fs::path out = folder_ / "out" / "trajectory.txt";
  const fs::path covariances = folder_ / "out" / "covariances.txt";
  ASSERT_EQ(run("--sequence " + sequence_.string() + " --out " + out.string() + " --covariances " +
                covariances.string()),
            0)
      << output_;
  const Trajectory trajectory = readTrajectory(out, TrajectoryFormat::kKitti);
  ASSERT_EQ(trajectory.size(), 6u);
  EXPECT_TRUE(trajectory.poses[0].isApprox(Pose3::Identity()));
  const double travelled = trajectory.poses[5].translation().norm();
  EXPECT_GT(travelled, 1.0);
  EXPECT_LT(travelled, 5 * 3.5);
  const std::vector<odometry::FrameCovariance> frames = odometry::readCovariances(covariances);
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_EQ(frames[0].flags, static_cast<unsigned>(odometry::kOdometryInitial));
  for (std::size_t i = 1; i < 6; ++i) EXPECT_EQ(frames[i].flags, 0u);
  EXPECT_NE(output_.find("6 frames"), std::string::npos) << output_;
  EXPECT_NE(output_.find("0 failed"), std::string::npos) << output_;
}

// One body in every layout: the LiDAR by default (x forward), camera 0 when asked (z forward),
// one the other conjugated by the calibration's Tr.
TEST_F(OdometryCli, WritesTheLidarUnlessCameraZeroIsAsked) {
  const fs::path lidar = folder_ / "lidar.txt", camera = folder_ / "camera0.txt";
  ASSERT_EQ(run("--sequence " + sequence_.string() + " --out " + lidar.string() + " --quiet"), 0)
      << output_;
  ASSERT_EQ(run("--sequence " + sequence_.string() + " --out " + camera.string() +
                " --frame camera0 --quiet"),
            0)
      << output_;
  const Trajectory l = readTrajectory(lidar), c = readTrajectory(camera);
  ASSERT_EQ(l.size(), 6u);
  ASSERT_EQ(c.size(), 6u);
  EXPECT_GT(l.poses[5].translation().x(), 1.0);  // the car drives forward: the LiDAR's +x
  EXPECT_GT(c.poses[5].translation().z(), 1.0);  // camera 0's +z
  const Pose3 b = Sequence::open(sequence_)->camera0FromLidar();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(c.poses[i].isApprox(b * l.poses[i] * b.inverse(), 1e-6)) << i;
  }
}

TEST_F(OdometryCli, WritesTumWithTheSequenceTimes) {
  const fs::path out = folder_ / "trajectory.tum";
  ASSERT_EQ(run("--sequence " + sequence_.string() + " --out " + out.string() +
                " --format tum --threads 1 --quiet"),
            0)
      << output_;
  const Trajectory trajectory = readTrajectory(out, TrajectoryFormat::kTum);
  ASSERT_EQ(trajectory.size(), 6u);
  EXPECT_NEAR(trajectory.stamps[5], 0.5, 1e-9);
}

TEST_F(OdometryCli, ReadsTheShippedConfigurationAndRejectsUnknownKeys) {
  const fs::path out = folder_ / "trajectory.txt";
  const fs::path shipped = fs::path(PIDLOC_SOURCE_DIR) / "configs" / "odometry.yaml";
  EXPECT_EQ(run("--sequence " + sequence_.string() + " --out " + out.string() + " --config " +
                shipped.string() + " --quiet"),
            0)
      << output_;
  const fs::path typo = folder_ / "typo.yaml";
  std::ofstream(typo) << "odometry:\n  voxel_sise: 0.5\n";
  EXPECT_NE(run("--sequence " + sequence_.string() + " --out " + out.string() + " --config " +
                typo.string()),
            0);
  EXPECT_NE(output_.find("voxel_sise"), std::string::npos) << output_;
}

TEST_F(OdometryCli, BadArgumentsExitNonZeroWithOneLine) {
  const std::string out = " --out " + (folder_ / "t.txt").string();
  const std::string cases[] = {
      "",                                                          // nothing
      out,                                                         // no --sequence
      "--sequence " + (folder_ / "missing").string() + out,        // no such folder
      "--sequence " + folder_.string() + out,                      // not a sequence
      "--sequence " + sequence_.string() + out + " --format xyz",  // unknown format
      "--sequence " + sequence_.string() + out + " --threads -2",  // negative threads
  };
  for (const std::string& args : cases) {
    SCOPED_TRACE(args);
    EXPECT_NE(run(args), 0);
    std::size_t lines = 0;
    for (char c : output_) lines += c == '\n';
    EXPECT_EQ(lines, 1u) << output_;
  }
  EXPECT_FALSE(fs::exists(folder_ / "t.txt"));
}

}  // namespace
}  // namespace pidloc
