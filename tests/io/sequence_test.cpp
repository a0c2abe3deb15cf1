#include "pidloc/io/sequence.h"

#include <fmt/format.h>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/image.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/text.h"
#include "pidloc/io/trajectory.h"
#include "test_support.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::expectDataError;
using testing::rawDate;
using testing::rawDrive;
using testing::ScratchDir;
using testing::sharedData;
using testing::writeText;

// A three-frame raw drive made of real files: the real calibration, three real scans, the real
// first OXTS packet and two more 1 m and 2 m ahead along its heading.
fs::path makeRawDrive(const fs::path& root) {
  const fs::path date = root / "2011_09_26", drive = date / "2011_09_26_drive_0001_sync";
  for (const char* f : {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"}) {
    fs::create_directories(date);
    fs::copy_file(rawDate() / f, date / f);
  }
  fs::create_directories(drive / "velodyne_points" / "data");
  fs::create_directories(drive / "oxts" / "data");
  fs::copy_file(rawDrive() / "oxts" / "dataformat.txt", drive / "oxts" / "dataformat.txt");
  const std::string stamps_text = readTextFile(rawDrive() / "velodyne_points" / "timestamps.txt");
  const std::vector<TextLine> stamps = splitLines(stamps_text);
  std::string three;
  const OxtsPacket first = readOxtsPacket(rawDrive() / "oxts" / "data" / "0000000000.txt");
  const LocalEnuFrame enu({first.lat, first.lon, first.alt});
  for (int i = 0; i < 3; ++i) {
    const std::string name = fmt::format("{:010d}", i);
    fs::copy_file(sharedData() / "kitti_velodyne_scans" / fmt::format("{:06d}.bin", i),
                  drive / "velodyne_points" / "data" / (name + ".bin"));
    Pose3 pose = enu.poseOf(first);
    pose.translation() += pose.linear() * Eigen::Vector3d(double(i), 0.0, 0.0);
    OxtsPacket packet = first;
    enu.setPose(pose, &packet);
    writeOxtsPacket(drive / "oxts" / "data" / (name + ".txt"), packet);
    three += std::string(stamps[i].text) + "\n";
    if (i < 2) {
      cv::Mat image(375, 1242, CV_8UC3, cv::Scalar(10 * i, 20, 30));
      writeImage(drive / "image_02" / "data" / (name + ".png"), image);
    }
  }
  writeText(drive / "velodyne_points" / "timestamps.txt", three);
  return drive;
}

TEST(Sequence, OpensARawDriveMadeOfRealFiles) {
  ScratchDir dir;
  const auto sequence = Sequence::open(makeRawDrive(dir.path()));
  EXPECT_EQ(sequence->layout(), "kitti_raw");
  ASSERT_EQ(sequence->size(), 3u);
  EXPECT_NEAR(sequence->time(1) - sequence->time(0), 0.1037, 0.005);
  EXPECT_EQ(sequence->scan(2).size(),
            fs::file_size(sharedData() / "kitti_velodyne_scans" / "000002.bin") / 16);
  EXPECT_EQ(sequence->camera().image_size, cv::Size(1242, 375));
  EXPECT_NEAR(sequence->camera().K(0, 0), 721.5377, 1e-4);
  ASSERT_TRUE(sequence->groundTruth().has_value());
  const std::vector<Pose3>& gt = *sequence->groundTruth();
  // The LiDAR moves with the IMU: 1 m between frames, along the LiDAR's own forward axis.
  const Pose3 step = gt[0].inverse() * gt[1];
  EXPECT_NEAR(step.translation().norm(), 1.0, 1e-3);
  EXPECT_GT(step.translation().x(), 0.99);
  EXPECT_TRUE(sequence->hasImage(1));
  EXPECT_FALSE(sequence->hasImage(2));
  EXPECT_EQ(sequence->image(1).at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  expectDataError([&] { sequence->image(2); }, {"0000000002.png", "no such file"});
}

// A bad OXTS packet beyond the frames asked for does not stop a short run; read whole, the drive
// names it.
TEST(Sequence, APacketBeyondMaxFramesIsNotRead) {
  ScratchDir dir;
  const fs::path drive = makeRawDrive(dir.path());
  writeText(drive / "oxts" / "data" / "0000000002.txt", "");
  expectDataError([&] { Sequence::open(drive); }, {"0000000002.txt"});
  const auto first_two = Sequence::open(drive, 2);
  EXPECT_EQ(first_two->size(), 2u);
  EXPECT_EQ(first_two->oxts()->size(), 2u);
  EXPECT_EQ(first_two->groundTruth()->size(), 2u);
  // More frames than there are: all of them, the bad packet included.
  expectDataError([&] { Sequence::open(drive, 5); }, {"0000000002.txt"});
}

TEST(Sequence, TimestampCountMustMatchTheScans) {
  ScratchDir dir;
  const fs::path drive = makeRawDrive(dir.path());
  writeText(drive / "velodyne_points" / "timestamps.txt", "2011-09-26 13:02:25.964389445\n");
  expectDataError([&] { Sequence::open(drive); }, {"timestamps.txt", "3 timestamps", "1"});
}

// A deleted scan is named as the missing file, not as a timestamp count.
TEST(Sequence, AMissingScanIsNamed) {
  ScratchDir dir;
  const fs::path drive = makeRawDrive(dir.path());
  fs::remove(drive / "velodyne_points" / "data" / "0000000001.bin");
  expectDataError([&] { Sequence::open(drive); }, {"0000000001.bin", "a scan for every frame",
                                                   "from 0000000000.bin to 0000000002.bin"});
  fs::remove(drive / "velodyne_points" / "data" / "0000000002.bin");
  expectDataError([&] { Sequence::open(drive); },
                  {"0000000001.bin", "a scan for each of the 3 times", "end at 0000000000.bin"});
}

// A scan named by a number too long for 64 bits is a gap like any other, not std::out_of_range
// (found by fuzz/fuzz_sequence_times.cpp: a timestamp line's digits as a file name).
TEST(Sequence, AScanNumberBeyond64BitsIsNamedAsAGap) {
  ScratchDir dir;
  const fs::path drive = makeRawDrive(dir.path());
  writeText(drive / "velodyne_points" / "data" / "20110926130225964389445.bin", "");
  expectDataError([&] { Sequence::open(drive); },
                  {"a scan for every frame", "from 0000000002.bin to 20110926130225964389445.bin"});
}

// The OXTS packets belong to the scans only when their times agree.
TEST(Sequence, OxtsTimesAreCheckedAgainstTheScans) {
  ScratchDir dir;
  const fs::path drive = makeRawDrive(dir.path());
  const std::string scans = readTextFile(drive / "velodyne_points" / "timestamps.txt");
  const std::vector<TextLine> lines = splitLines(scans);
  // KITTI's own offsets (10-25 ms) pass.
  writeText(drive / "oxts" / "timestamps.txt",
            "2011-09-26 13:02:25.964389445\n2011-09-26 13:02:26.074347616\n"
            "2011-09-26 13:02:26.174598199\n");
  EXPECT_EQ(Sequence::open(drive)->size(), 3u);
  // The second packet 80 ms late (still before the third).
  writeText(drive / "oxts" / "timestamps.txt", std::string(lines[0].text) +
                                                   "\n2011-09-26 13:02:26.134281661\n" +
                                                   std::string(lines[2].text) + "\n");
  expectDataError([&] { Sequence::open(drive); },
                  {"oxts/timestamps.txt", "line 2", "the time of scan 1 within 0.05 s"});
  // Out of order.
  writeText(drive / "oxts" / "timestamps.txt", std::string(lines[1].text) + "\n" +
                                                   std::string(lines[0].text) + "\n" +
                                                   std::string(lines[2].text) + "\n");
  expectDataError([&] { Sequence::open(drive); },
                  {"oxts/timestamps.txt", "line 2", "increasing timestamps"});
}

TEST(Sequence, EmptyDirectoryIsAnError) {
  ScratchDir dir;
  fs::create_directories(dir / "empty");
  expectDataError([&] { Sequence::open(dir / "empty"); },
                  {"empty", "raw drive", "odometry sequence"});
  const fs::path drive = makeRawDrive(dir.path());
  for (const auto& e : fs::directory_iterator(drive / "velodyne_points" / "data"))
    fs::remove(e.path());
  expectDataError([&] { Sequence::open(drive); },
                  {"velodyne_points/data", "at least one .bin", "empty folder"});
}

TEST(Sequence, OpensAnOdometrySequenceWithGroundTruthInTheLidarFrame) {
  ScratchDir dir;
  const fs::path seq = dir / "sequences" / "04";
  fs::create_directories(seq / "velodyne");
  const CamToCamCalibration cam = readCamToCamCalibration(rawDate() / "calib_cam_to_cam.txt");
  OdometryCalibration calibration;
  for (int i = 0; i < 4; ++i) calibration.P[i] = cam.cameras[i].P_rect;
  calibration.velo_to_cam = readRigidCalibration(rawDate() / "calib_velo_to_cam.txt").transform();
  writeOdometryCalibration(seq / "calib.txt", calibration);
  std::string poses, times;
  const std::string gt_text = readTextFile(sharedData() / "kitti_odometry_gt/poses/04.txt");
  const std::vector<TextLine> gt_lines = splitLines(gt_text);
  for (int i = 0; i < 4; ++i) {
    fs::copy_file(sharedData() / "kitti_velodyne_scans" / fmt::format("{:06d}.bin", i),
                  seq / "velodyne" / fmt::format("{:06d}.bin", i));
    poses += std::string(gt_lines[i].text) + "\n";
    times += fmt::format("{}\n", 0.1 * i);
  }
  writeText(dir / "poses" / "04.txt", poses);
  writeText(seq / "times.txt", times);
  const auto sequence = Sequence::open(seq);
  EXPECT_EQ(sequence->layout(), "kitti_odometry");
  ASSERT_EQ(sequence->size(), 4u);
  ASSERT_TRUE(sequence->groundTruth().has_value());
  // KITTI 04 drives straight ahead: in the LiDAR frame that is +x.
  const Pose3 last = (*sequence->groundTruth())[3];
  EXPECT_GT(last.translation().x(), 2.0);
  EXPECT_LT(std::abs(last.translation().y()), 0.2 * last.translation().x());

  // The vehicle (IMU) frame is KITTI's raw calibration, the real file's, unless the sequence
  // brings its own.
  const Pose3 kitti =
      readRigidCalibration(rawDate() / "calib_imu_to_velo.txt").transform().inverse();
  ASSERT_TRUE(sequence->vehicleFromLidar());
  EXPECT_TRUE(sequence->vehicleFromLidar()->isApprox(kitti, 1e-9));
  writeText(seq / "calib_imu_to_velo.txt",
            "calib_time: now\nR: 1 0 0 0 1 0 0 0 1\nT: -1.0 0.0 -0.5\n");
  const auto own = Sequence::open(seq);
  EXPECT_NEAR(own->vehicleFromLidar()->translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(own->vehicleFromLidar()->translation().z(), 0.5, 1e-12);
}

}  // namespace
}  // namespace pidloc
