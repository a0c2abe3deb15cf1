// What `pidloc simulate` writes: real KITTI layouts that the io readers take without a special
// path, byte-identical for a seed, atomic, and refusing bad input.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "pidloc/io/cross_view.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/io/image.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/sequence.h"
#include "pidloc/io/text.h"
#include "pidloc/sim/drive_path.h"
#include "pidloc/sim/kitti_rig.h"
#include "pidloc/sim/simulator.h"
#include "sim_test_support.h"

namespace pidloc::sim {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

SimulationConfig smallConfig(std::size_t frames) {
  SimulationConfig c;
  c.frames = frames;
  c.image_size = cv::Size(621, 188);  // half KITTI size keeps the test quick
  c.lidar.azimuth_steps = 1000;
  c.ground.margin = 40.0;
  return c;
}

std::map<std::string, std::string> filesUnder(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = readTextFile(e.path());
  }
  return files;
}

TEST(Simulator, WritesRealLayoutsThatTheReadersTake) {
  ScratchDir dir;
  SimulationConfig config = smallConfig(12);
  config.cross_area_drives = 1;
  const fs::path out = dir / "drive";
  const SimulationSummary summary =
      simulate(testing::kitti00(), testing::kitti00Times(), config, out);
  EXPECT_EQ(summary.frames, 24u);
  ASSERT_EQ(summary.drives.size(), 2u);

  const fs::path drive = out / "raw_data" / config.date / summary.drives[0];
  const auto sequence = Sequence::open(drive);
  EXPECT_EQ(sequence->layout(), "kitti_raw");
  ASSERT_EQ(sequence->size(), 12u);
  EXPECT_GT(sequence->scan(5).size(), 30000u);
  EXPECT_EQ(sequence->image(5).size(), config.image_size);
  EXPECT_NEAR(sequence->time(11) - sequence->time(0), testing::kitti00Times()[11], 1e-6);
  ASSERT_TRUE(sequence->groundTruth().has_value());

  // Satellite: the GeoTIFF opens, and every frame has its 512 px tile.
  const SatelliteMap map = SatelliteMap::open(out / "satellite" / (summary.drives[0] + ".tif"));
  EXPECT_NEAR(map.metresPerPixel(), cross_view::metresPerPixel(), 1e-12);
  const auto train = readSplitFile(out / "train_files.txt");
  const auto test2 = readSplitFile(out / "test2_files.txt");
  const auto test1 = readSplitFile(out / "test1_files.txt");
  // A 12-frame drive holds out every fifth frame (blocks of a tenth of the drive) for test1.
  EXPECT_EQ(train.size(), 10u);
  EXPECT_EQ(test1.size(), 2u);
  EXPECT_TRUE(test1[0].shift_x.has_value());
  EXPECT_EQ(test2.size(), 12u);
  EXPECT_TRUE(test2[0].shift_x.has_value());
  EXPECT_EQ(test2[0].drive, summary.drives[1]);
  const CrossViewLayout layout(out);
  EXPECT_EQ(readImage(layout.satelliteTile(train[3]), cv::Size(512, 512)).size(),
            cv::Size(512, 512));
  EXPECT_TRUE(fs::exists(layout.groundImage(train[3])));
  // No staging folder is left beside the output.
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path().filename(), "drive");
}

TEST(Simulator, OxtsToEnuRecoversTheSimulatedPoses) {
  ScratchDir dir;
  const SimulationConfig config = smallConfig(8);
  const fs::path out = dir / "drive";
  simulate(testing::kitti00(), testing::kitti00Times(), config, out);
  const DrivePath path =
      drivePathFromKitti(testing::kitti00(), testing::kitti00Times(), 0, 8, 0.0, kittiRig());
  const LocalEnuFrame enu(config.origin);
  const fs::path oxts = out / "raw_data" / config.date / driveName(config, 0) / "oxts" / "data";
  for (std::size_t i = 0; i < 8; ++i) {
    const Pose3 read = enu.poseOf(readOxtsPacket(oxts / fmt::format("{:010d}.txt", i)));
    EXPECT_LT((read.translation() - path.imu_poses[i].translation()).norm(), 1e-3) << "frame " << i;
    const double angle =
        Eigen::AngleAxisd(read.linear().transpose() * path.imu_poses[i].linear()).angle();
    EXPECT_LT(angle * 180.0 / M_PI, 1e-3) << "frame " << i;
  }
}

TEST(Simulator, SameSeedIsByteIdenticalOtherSeedIsAnotherWorld) {
  ScratchDir dir;
  const SimulationConfig config = smallConfig(3);
  simulate(testing::kitti00(), testing::kitti00Times(), config, dir / "a");
  simulate(testing::kitti00(), testing::kitti00Times(), config, dir / "b");
  SimulationConfig other = config;
  other.seed = 2;
  simulate(testing::kitti00(), testing::kitti00Times(), other, dir / "c");
  const auto a = filesUnder(dir / "a"), b = filesUnder(dir / "b"), c = filesUnder(dir / "c");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a)
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs between equal seeds";
  // Another seed: another style and layout, so the satellite view differs substantially.
  const std::string tile = "satmap/" + config.date + "/" + driveName(config, 0) + "/0000000001.png";
  const cv::Mat ta = readImage(dir / "a" / tile), tc = readImage(dir / "c" / tile);
  EXPECT_GT(cv::norm(ta, tc, cv::NORM_L1) / double(ta.total() * 3), 15.0);
}

TEST(Simulator, BadInputIsRefusedAndNothingIsWritten) {
  ScratchDir dir;
  SimulationConfig config = smallConfig(0);
  EXPECT_THROW(simulate(testing::kitti00(), {}, config, dir / "zero"), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "zero"));

  config.frames = 2;
  fs::create_directories(dir / "taken");
  std::ofstream(dir / "taken" / "keep.txt") << "precious";
  EXPECT_THROW(simulate(testing::kitti00(), {}, config, dir / "taken"), DataError);
  EXPECT_EQ(readTextFile(dir / "taken" / "keep.txt"), "precious");

  Trajectory short_trajectory = testing::kitti00();
  short_trajectory.poses.resize(1);
  EXPECT_THROW(simulate(short_trajectory, {}, config, dir / "short"), std::invalid_argument);
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path().filename(), "taken");
}

TEST(SimulateCommand, BrokenTrajectoryLineIsAClearErrorAndWritesNothing) {
  ScratchDir dir;
  std::string text = readTextFile(testing::sharedData() / "kitti_odometry_gt" / "poses" / "04.txt");
  const std::size_t third = text.find('\n', text.find('\n') + 1);
  text.insert(third + 1, "1 0 0 0 0 1 0 0 0 0 1\n");
  std::ofstream(dir / "broken.txt") << text;
  const std::string command = fmt::format(
      "{}/bin/pidloc simulate --out {} --frames 2 --trajectory {} > {} 2>&1", PIDLOC_BINARY_DIR,
      (dir / "out").string(), (dir / "broken.txt").string(), (dir / "log.txt").string());
  EXPECT_NE(std::system(command.c_str()), 0);
  const std::string log = readTextFile(dir / "log.txt");
  EXPECT_NE(log.find("broken.txt:line 3"), std::string::npos) << log;
  EXPECT_NE(log.find("12 numbers"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const std::string zero =
      fmt::format("{}/bin/pidloc simulate --out {} --frames 0 > {} 2>&1", PIDLOC_BINARY_DIR,
                  (dir / "out").string(), (dir / "log.txt").string());
  EXPECT_NE(std::system(zero.c_str()), 0);
  EXPECT_NE(readTextFile(dir / "log.txt").find("--frames"), std::string::npos);
}

}  // namespace
}  // namespace pidloc::sim
