#include "pidloc/io/trajectory.h"

#include <fmt/format.h>

#include "pidloc/io/text.h"
#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;
using testing::sharedData;
using testing::writeText;

TEST(KittiTrajectory, ReadsAllElevenGroundTruthsWithTheirLineCounts) {
  const std::size_t expected[11] = {4541, 1101, 4661, 801, 271, 2761, 1101, 1101, 4071, 1591, 1201};
  for (int seq = 0; seq <= 10; ++seq) {
    const auto name = fmt::format("{:02d}.txt", seq);
    const Trajectory t = readTrajectory(sharedData() / "kitti_odometry_gt" / "poses" / name);
    EXPECT_EQ(t.size(), expected[seq]) << name;
    EXPECT_FALSE(t.hasStamps());
    EXPECT_LT(t.poses.front().translation().norm(), 1e-6) << "KITTI starts at the origin";
    for (const Pose3& p : t.poses) ASSERT_TRUE(isRotation(p.linear(), 1e-9));
    const std::vector<double> times =
        readTimes(sharedData() / "kitti_odometry_gt" / "times" / name);
    EXPECT_EQ(times.size(), expected[seq]) << name;
  }
}

TEST(KittiTrajectory, SecondPoseOfSequence00HasItsFileValues) {
  const Trajectory t = readTrajectory(sharedData() / "kitti_odometry_gt" / "poses" / "00.txt");
  EXPECT_NEAR(t.poses[1].translation().x(), -4.690294e-02, 1e-9);
  EXPECT_NEAR(t.poses[1].translation().y(), -2.839928e-02, 1e-9);
  EXPECT_NEAR(t.poses[1].translation().z(), 8.586941e-01, 1e-9);
}

TEST(KittiTrajectory, PoseLineWithElevenNumbersNamesFileAndLine) {
  ScratchDir dir;
  writeText(dir / "bad.txt",
            "1 0 0 0 0 1 0 0 0 0 1 0\n"
            "1 0 0 0 0 1 0 0 0 0 1\n");
  expectDataError([&] { readTrajectory(dir / "bad.txt", TrajectoryFormat::kKitti); },
                  {"bad.txt", "line 2", "12 numbers", "11"});
}

TEST(KittiTrajectory, RejectsNonOrthonormalRotationAndBadTokens) {
  expectDataError([] { parseKittiTrajectory("1 0 0 0 0 2 0 0 0 0 1 0\n", "t.txt"); },
                  {"t.txt", "line 1", "orthonormal"});
  expectDataError([] { parseKittiTrajectory("1 0 0 0 0 1 0 0 0 0 1 abc\n", "t.txt"); },
                  {"line 1", "a number", "'abc'"});
  expectDataError([] { parseKittiTrajectory("1 0 0 nan 0 1 0 0 0 0 1 0\n", "t.txt"); }, {"finite"});
}

TEST(Trajectory, EmptyFileIsAnError) {
  ScratchDir dir;
  writeText(dir / "empty.txt", "");
  expectDataError([&] { readTrajectory(dir / "empty.txt"); }, {"empty.txt", "at least one pose"});
  expectDataError([&] { readTrajectory(dir / "missing.txt"); }, {"missing.txt", "cannot open"});
}

TEST(Trajectory, KittiAndTumRoundTripAndDetection) {
  ScratchDir dir;
  Trajectory t = readTrajectory(sharedData() / "kitti_odometry_gt" / "poses" / "04.txt");
  t.stamps = readTimes(sharedData() / "kitti_odometry_gt" / "times" / "04.txt");
  writeTrajectory(dir / "k.txt", t, TrajectoryFormat::kKitti);
  writeTrajectory(dir / "t.txt", t, TrajectoryFormat::kTum);
  const std::string k_text = readTextFile(dir / "k.txt");
  const std::string t_text = readTextFile(dir / "t.txt");
  EXPECT_EQ(detectTrajectoryFormat(k_text, "k"), TrajectoryFormat::kKitti);
  EXPECT_EQ(detectTrajectoryFormat(t_text, "t"), TrajectoryFormat::kTum);
  for (const Trajectory& back : {readTrajectory(dir / "k.txt"), readTrajectory(dir / "t.txt")}) {
    ASSERT_EQ(back.size(), t.size());
    for (std::size_t i = 0; i < t.size(); i += 17) {
      EXPECT_LT((back.poses[i].matrix() - t.poses[i].matrix()).norm(), 1e-7);
    }
  }
  EXPECT_TRUE(readTrajectory(dir / "t.txt").hasStamps());
  // No temporary files are left beside the outputs.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 2u);
}

TEST(TumTrajectory, CommentsAllowedAndBadQuaternionRejected) {
  const Trajectory t = parseTumTrajectory("# t x y z qx qy qz qw\n0.5 1 2 3 0 0 0 1\n", "a.tum");
  EXPECT_EQ(t.size(), 1u);
  EXPECT_DOUBLE_EQ(t.stamps[0], 0.5);
  expectDataError([] { parseTumTrajectory("0 1 2 3 0 0 0 2\n", "a.tum"); }, {"unit quaternion"});
  expectDataError([] { parseTumTrajectory("1 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n", "a.tum"); },
                  {"line 2", "increasing timestamps"});
  // A duplicated stamp: evo-style matching would pair every pose after it with nothing.
  expectDataError(
      [] { parseTumTrajectory("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "a.tum"); },
      {"a.tum", "line 3", "increasing timestamps"});
}

TEST(Times, RejectsDecreasingTimes) {
  expectDataError([] { parseTimes("0.0\n0.2\n0.1\n", "times.txt"); }, {"times.txt", "line 3"});
  expectDataError([] { parseTimes("0.0\n0.1\n0.1\n", "times.txt"); },
                  {"times.txt", "line 3", "increasing times"});
}

}  // namespace
}  // namespace pidloc
