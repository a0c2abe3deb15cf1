// Runs the real `pidloc traj-eval` on KITTI odometry sequence 04's ground truth against copies
// perturbed in known ways.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "pidloc/io/trajectory.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

const fs::path kProgram = fs::path(PIDLOC_BINARY_DIR) / "bin" / "pidloc";
const fs::path kSequence04 =
    fs::path(PIDLOC_SHARED_DATA) / "kitti_odometry_gt" / "poses" / "04.txt";
const fs::path kTimes04 = fs::path(PIDLOC_SHARED_DATA) / "kitti_odometry_gt" / "times" / "04.txt";

std::string readAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class TrajEvalCli : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = scratch_.path(); }

  // Exit status of `pidloc traj-eval ARGS`; stdout and stderr kept for the checks.
  int run(const std::string& args) {
    const std::string command = kProgram.string() + " traj-eval " + args + " >" +
                                (folder_ / "stdout.txt").string() + " 2>" +
                                (folder_ / "stderr.txt").string();
    const int status = std::system(command.c_str());
    stdout_ = readAll(folder_ / "stdout.txt");
    stderr_ = readAll(folder_ / "stderr.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // Sequence 04 moved by a constant offset and scaled along its length by 1 % (drift), and
  // turned by a small constant rotation.
  fs::path perturbedCopy(std::size_t drop_last = 0) {
    Trajectory t = readTrajectory(kSequence04);
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
    for (Pose3& p : t.poses) {
      p.translation() = turn * (1.01 * p.translation()) + Eigen::Vector3d(0.5, -0.2, 1.0);
      p.linear() = turn * p.linear();
    }
    t.poses.resize(t.poses.size() - drop_last);
    const fs::path path = folder_ / (drop_last ? "short.txt" : "perturbed.txt");
    writeTrajectory(path, t, TrajectoryFormat::kKitti);
    return path;
  }

  // main.cpp reports failures through spdlog, whose default logger writes to stdout.
  std::string messages() const { return stdout_ + stderr_; }

  ScratchDir scratch_;
  fs::path folder_;
  std::string stdout_, stderr_;
};

TEST_F(TrajEvalCli, WritesTheDesignKeysForSequence04) {
  ASSERT_TRUE(fs::exists(kProgram)) << kProgram;
  const fs::path est = perturbedCopy();
  const fs::path json_path = folder_ / "out" / "metrics.json";
  ASSERT_EQ(run("--gt " + kSequence04.string() + " --est " + est.string() +
                " --align sim3 --delta 10 --json " + json_path.string() + " --plot " +
                (folder_ / "plots").string()),
            0)
      << stderr_;

  const nlohmann::json json = nlohmann::json::parse(readAll(json_path));
  EXPECT_EQ(json["poses"], 271);
  EXPECT_EQ(json["alignment"], "sim3");
  for (const char* key : {"rmse", "mean", "median", "max"}) {
    ASSERT_TRUE(json["ape_trans_m"][key].is_number()) << key;
  }
  for (const char* key : {"rmse", "mean"}) {
    ASSERT_TRUE(json["rpe_trans_m"][key].is_number()) << key;
    ASSERT_TRUE(json["rpe_rot_deg"][key].is_number()) << key;
  }
  ASSERT_TRUE(json["kitti_t_err_pct"].is_number());
  ASSERT_TRUE(json["kitti_r_err_deg_per_100m"].is_number());
  // A similarity of the truth: sim3 undoes it all, scale included.
  EXPECT_LT(json["ape_trans_m"]["max"].get<double>(), 1e-4);
  EXPECT_NEAR(json["alignment_scale"].get<double>(), 1.0 / 1.01, 1e-6);
  EXPECT_LT(json["kitti_t_err_pct"].get<double>(), 1e-3);
  EXPECT_NE(stdout_.find("271 poses"), std::string::npos) << stdout_;
  EXPECT_TRUE(fs::exists(folder_ / "plots" / "trajectory.png"));
  EXPECT_TRUE(fs::exists(folder_ / "plots" / "ape_over_distance.png"));
}

TEST_F(TrajEvalCli, WithoutAlignmentTheDriftShows) {
  const fs::path est = perturbedCopy();
  const fs::path json_path = folder_ / "metrics.json";
  ASSERT_EQ(run("--gt " + kSequence04.string() + " --est " + est.string() + " --json " +
                json_path.string()),
            0)
      << stderr_;
  const nlohmann::json json = nlohmann::json::parse(readAll(json_path));
  EXPECT_EQ(json["alignment"], "none");
  EXPECT_GT(json["ape_trans_m"]["rmse"].get<double>(), 1.0);
  // The rotation cancels in relative motion; the 1 % scale gives about 1 % t_err.
  EXPECT_NEAR(json["kitti_t_err_pct"].get<double>(), 1.0, 0.05);
}

TEST_F(TrajEvalCli, BadArgumentsExitNonZeroWithOneLine) {
  const std::string json = " --json " + (folder_ / "m.json").string();
  const std::string gt = " --gt " + kSequence04.string();
  EXPECT_NE(run(gt + " --est " + kSequence04.string() + " --align se4" + json), 0);
  EXPECT_NE(stderr_.find("--align"), std::string::npos) << stderr_;
  EXPECT_EQ(std::count(stderr_.begin(), stderr_.end(), '\n'), 1) << stderr_;

  EXPECT_NE(run(gt + " --est " + (folder_ / "missing.txt").string() + json), 0);
  EXPECT_NE(run(gt + " --est " + kSequence04.string() + " --delta 0" + json), 0);
  EXPECT_NE(run(gt + " --est " + kSequence04.string()), 0);  // no --json
  EXPECT_NE(run(gt + json), 0);                              // no --est
  EXPECT_FALSE(fs::exists(folder_ / "m.json"));
}

TEST_F(TrajEvalCli, BadInputFilesExitNonZeroNamingTheProblem) {
  const std::string json = " --json " + (folder_ / "m.json").string();
  const std::string gt = " --gt " + kSequence04.string();

  EXPECT_NE(run(gt + " --est " + perturbedCopy(1).string() + json), 0);
  EXPECT_NE(messages().find("271"), std::string::npos) << messages();
  EXPECT_NE(messages().find("270"), std::string::npos) << messages();

  const fs::path skewed = folder_ / "skewed.txt";
  std::ofstream(skewed) << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0.3 0 0 0 1 0 0 0 0 1 0\n";
  EXPECT_NE(run(gt + " --est " + skewed.string() + json), 0);
  EXPECT_NE(messages().find("line 2"), std::string::npos) << messages();

  const fs::path empty = folder_ / "empty.txt";
  std::ofstream{empty};
  EXPECT_NE(run(gt + " --est " + empty.string() + json), 0);
  EXPECT_NE(messages().find("empty.txt"), std::string::npos) << messages();
  EXPECT_FALSE(fs::exists(folder_ / "m.json"));
}

TEST_F(TrajEvalCli, BatchWritesOneTableAndACombinedJson) {
  const fs::path est = perturbedCopy();
  std::ofstream(folder_ / "list.txt")
      << "# name gt est\n"
      << "04-self " << kSequence04.string() << " " << kSequence04.string() << "\n"
      << "04-perturbed " << kSequence04.string() << " perturbed.txt\n";
  ASSERT_EQ(
      run("--batch " + (folder_ / "list.txt").string() + " --align se3 --json " +
          (folder_ / "all.json").string() + " --markdown " + (folder_ / "table.md").string() +
          " --csv " + (folder_ / "table.csv").string() + " --plot " + (folder_ / "plots").string()),
      0)
      << stderr_;
  const nlohmann::json json = nlohmann::json::parse(readAll(folder_ / "all.json"));
  EXPECT_NEAR(json["04-self"]["ape_trans_m"]["rmse"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(json["04-perturbed"]["poses"], 271);
  const std::string csv = readAll(folder_ / "table.csv");
  EXPECT_NE(csv.find("\n04-self,271,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n04-perturbed,271,"), std::string::npos) << csv;
  EXPECT_NE(readAll(folder_ / "table.md").find("| 04-perturbed | 271 |"), std::string::npos);
  EXPECT_TRUE(fs::exists(folder_ / "plots" / "trajectory.png"));  // one ground truth: one plot

  // --est repeated against one --gt: the same table without a list file.
  ASSERT_EQ(
      run("--gt " + kSequence04.string() + " --est " + kSequence04.string() + " --est " +
          est.string() + " --name self --name perturbed --json " + (folder_ / "two.json").string()),
      0)
      << stderr_;
  const nlohmann::json two = nlohmann::json::parse(readAll(folder_ / "two.json"));
  EXPECT_TRUE(two.contains("self"));
  EXPECT_TRUE(two.contains("perturbed"));
}

TEST_F(TrajEvalCli, TumTrajectoriesAreAssociatedByTimestamp) {
  Trajectory gt = readTrajectory(kSequence04);
  gt.stamps = readTimes(kTimes04);
  ASSERT_EQ(gt.stamps.size(), gt.poses.size());
  // The estimate: every other pose, 3 ms late, without the first 20.
  Trajectory est;
  for (std::size_t i = 20; i < gt.size(); i += 2) {
    est.stamps.push_back(gt.stamps[i] + 0.003);
    est.poses.push_back(gt.poses[i]);
  }
  writeTrajectory(folder_ / "gt.tum", gt, TrajectoryFormat::kTum);
  writeTrajectory(folder_ / "est.tum", est, TrajectoryFormat::kTum);
  ASSERT_EQ(
      run("--gt " + (folder_ / "gt.tum").string() + " --est " + (folder_ / "est.tum").string() +
          " --format tum --json " + (folder_ / "m.json").string()),
      0)
      << stderr_;
  const nlohmann::json json = nlohmann::json::parse(readAll(folder_ / "m.json"));
  EXPECT_EQ(json["poses"].get<std::size_t>(), est.size());
  EXPECT_TRUE(json["associated_by_timestamp"].get<bool>());
  EXPECT_LT(json["ape_trans_m"]["max"].get<double>(), 1e-6);
}

// Sequence 04 with its times, as TUM.
Trajectory stamped04() {
  Trajectory gt = readTrajectory(kSequence04);
  gt.stamps = readTimes(kTimes04);
  return gt;
}

TEST_F(TrajEvalCli, AnEstimateScoredInPartIsWarnedAboutAndStrictFails) {
  const Trajectory gt = stamped04();
  Trajectory est = gt;
  // The second half half a period late: no ground-truth pose within 0.01 s of any of them.
  const std::size_t half = est.size() / 2;
  for (std::size_t i = half; i < est.size(); ++i) est.stamps[i] += 0.05;
  writeTrajectory(folder_ / "gt.tum", gt, TrajectoryFormat::kTum);
  writeTrajectory(folder_ / "est.tum", est, TrajectoryFormat::kTum);
  const std::string files = "--gt " + (folder_ / "gt.tum").string() + " --est " +
                            (folder_ / "est.tum").string() + " --json ";
  ASSERT_EQ(run(files + (folder_ / "m.json").string()), 0) << stderr_;
  const nlohmann::json json = nlohmann::json::parse(readAll(folder_ / "m.json"));
  const std::size_t unmatched = json["unmatched_estimate_poses"].get<std::size_t>();
  EXPECT_EQ(unmatched, est.size() - half);
  EXPECT_EQ(json["poses"].get<std::size_t>() + unmatched, est.size());
  EXPECT_NE(stderr_.find(std::to_string(unmatched) + " of " + std::to_string(est.size()) +
                         " estimate poses have no ground-truth pose"),
            std::string::npos)
      << stderr_;
  EXPECT_NE(run(files + (folder_ / "strict.json").string() + " --strict"), 0);
  EXPECT_NE(stderr_.find("--strict"), std::string::npos) << stderr_;
  EXPECT_FALSE(fs::exists(folder_ / "strict.json"));
}

TEST_F(TrajEvalCli, WritesEveryOutputOrNone) {
  std::ofstream(folder_ / "not_a_folder") << "a file\n";
  const std::string args = "--gt " + kSequence04.string() + " --est " + perturbedCopy().string() +
                           " --align se3 --json " + (folder_ / "m.json").string() + " --csv " +
                           (folder_ / "t.csv").string() + " --markdown " +
                           (folder_ / "not_a_folder" / "t.md").string();
  EXPECT_NE(run(args), 0);
  EXPECT_NE(stderr_.find("not_a_folder"), std::string::npos) << stderr_;
  EXPECT_FALSE(fs::exists(folder_ / "m.json"));
  EXPECT_FALSE(fs::exists(folder_ / "t.csv"));
  for (const auto& e : fs::directory_iterator(folder_)) {  // no temporary left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST_F(TrajEvalCli, Sim3AgainstAStillGroundTruthIsRefused) {
  Trajectory still = readTrajectory(kSequence04);
  for (Pose3& p : still.poses) p = Pose3::Identity();
  writeTrajectory(folder_ / "still.txt", still, TrajectoryFormat::kKitti);
  EXPECT_NE(run("--gt " + (folder_ / "still.txt").string() + " --est " + perturbedCopy().string() +
                " --align sim3 --json " + (folder_ / "m.json").string()),
            0);
  EXPECT_NE(stderr_.find("ground truth that moves"), std::string::npos) << stderr_;
  EXPECT_FALSE(fs::exists(folder_ / "m.json"));
}

TEST_F(TrajEvalCli, ARepeatedTimestampIsRefusedNamingItsLine) {
  Trajectory est = stamped04();
  est.stamps[10] = est.stamps[9];
  writeTrajectory(folder_ / "gt.tum", stamped04(), TrajectoryFormat::kTum);
  writeTrajectory(folder_ / "est.tum", est, TrajectoryFormat::kTum);
  EXPECT_NE(run("--gt " + (folder_ / "gt.tum").string() + " --est " +
                (folder_ / "est.tum").string() + " --json " + (folder_ / "m.json").string()),
            0);
  EXPECT_NE(stderr_.find("est.tum"), std::string::npos) << stderr_;
  EXPECT_NE(stderr_.find("line 11"), std::string::npos) << stderr_;
  EXPECT_NE(stderr_.find("increasing timestamps"), std::string::npos) << stderr_;
}

}  // namespace
}  // namespace pidloc
