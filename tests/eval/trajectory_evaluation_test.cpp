#include "pidloc/eval/trajectory_evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "pidloc/eval/batch_list.h"
#include "pidloc/eval/trajectory_report.h"
#include "pidloc/io/data_error.h"
#include "synthetic_trajectories.h"
#include "tests/support/scratch_dir.h"

namespace pidloc::eval {
namespace {
namespace fs = std::filesystem;
using pidloc::testing::ScratchDir;
using testing::helix;
using testing::straightLine;

Trajectory unstamped(std::vector<Pose3> poses) {
  Trajectory t;
  t.poses = std::move(poses);
  return t;
}

TEST(TrajectoryEvaluation, JsonHoldsEveryDesignKey) {
  const Trajectory gt = unstamped(straightLine(300, 1.0));
  const Trajectory est = unstamped(straightLine(300, 1.01));
  TrajectoryEvaluationOptions options;
  options.alignment = Alignment::kSe3;
  options.rpe.delta = 10;
  const TrajectoryEvaluation e = evaluateTrajectory(gt, est, options);
  EXPECT_TRUE(e.warnings.empty());

  const nlohmann::json json = evaluationToJson(e);
  EXPECT_EQ(json["poses"], 300);
  EXPECT_EQ(json["alignment"], "se3");
  for (const char* key : {"rmse", "mean", "median", "max"}) {
    EXPECT_TRUE(json["ape_trans_m"][key].is_number()) << key;
  }
  for (const char* key : {"rmse", "mean"}) {
    EXPECT_TRUE(json["rpe_trans_m"][key].is_number()) << key;
    EXPECT_TRUE(json["rpe_rot_deg"][key].is_number()) << key;
  }
  // RPE over 10 frames of a 1 % scale error: 0.1 m each.
  EXPECT_NEAR(json["rpe_trans_m"]["rmse"].get<double>(), 0.1, 1e-9);
  EXPECT_TRUE(json["kitti_t_err_pct"].is_number());
  EXPECT_TRUE(json["kitti_r_err_deg_per_100m"].is_number());
  EXPECT_EQ(json["rpe_delta"], 10);
}

TEST(TrajectoryEvaluation, Sim3ScaleCarriesIntoRpeAndKitti) {
  const Trajectory gt = unstamped(helix(200));
  Trajectory est = gt;
  for (Pose3& p : est.poses) p.translation() *= 3.0;
  TrajectoryEvaluationOptions options;
  options.alignment = Alignment::kSim3;
  const TrajectoryEvaluation e = evaluateTrajectory(gt, est, options);
  EXPECT_NEAR(e.ape.alignment.scale, 1.0 / 3.0, 1e-9);
  EXPECT_NEAR(e.ape.translation_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(e.rpe.translation_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(evaluationToJson(e)["alignment_scale"].get<double>(), 1.0 / 3.0, 1e-9);
}

TEST(TrajectoryEvaluation, TooShortGivesNullsAndWarningsNotACrash) {
  const Trajectory gt = unstamped(straightLine(5, 1.0));
  TrajectoryEvaluationOptions options;
  options.rpe.delta = 5;
  const TrajectoryEvaluation e = evaluateTrajectory(gt, gt, options);
  EXPECT_EQ(e.warnings.size(), 2u);  // RPE and KITTI
  const nlohmann::json json = evaluationToJson(e);
  EXPECT_TRUE(json["kitti_t_err_pct"].is_null());
  EXPECT_TRUE(json["kitti_r_err_deg_per_100m"].is_null());
  EXPECT_TRUE(json["rpe_trans_m"]["rmse"].is_null());
  EXPECT_TRUE(json["ape_trans_m"]["rmse"].is_number());
  EXPECT_NE(evaluationSummary(e).find("n/a"), std::string::npos);
}

// An estimate scored only in part says so: the poses left unpaired, and the share of the ground
// truth's span the pairs cover.
TEST(TrajectoryEvaluation, AnEstimateScoredInPartIsCountedAndWarnedAbout) {
  Trajectory gt = unstamped(helix(60)), est = unstamped(helix(60));
  for (std::size_t i = 0; i < 60; ++i) {
    gt.stamps.push_back(0.1 * double(i));
    // The last 30 stamps of the estimate fall between the ground truth's.
    est.stamps.push_back(i < 30 ? 0.1 * double(i) : 0.1 * double(i) + 0.05);
  }
  const TrajectoryEvaluation partial = evaluateTrajectory(gt, est);
  EXPECT_EQ(partial.poses, 30u);
  EXPECT_EQ(partial.unmatched_estimate_poses, 30u);
  EXPECT_NEAR(partial.ground_truth_coverage, 2.9 / 5.9, 1e-9);
  ASSERT_EQ(incompleteWarnings(partial).size(), 2u);
  EXPECT_NE(incompleteWarnings(partial)[0].find("30 of 60 estimate poses"), std::string::npos);
  EXPECT_NE(
      std::find(partial.warnings.begin(), partial.warnings.end(), incompleteWarnings(partial)[0]),
      partial.warnings.end());
  // Whole: nothing to say.
  EXPECT_TRUE(incompleteWarnings(evaluateTrajectory(gt, gt)).empty());
}

TEST(TrajectoryEvaluation, RejectsEmptyAndMismatchedTrajectories) {
  const Trajectory gt = unstamped(straightLine(5, 1.0));
  EXPECT_THROW(evaluateTrajectory(gt, Trajectory{}), std::invalid_argument);
  EXPECT_THROW(evaluateTrajectory(gt, unstamped(straightLine(6, 1.0))), std::invalid_argument);
}

TEST(TrajectoryReport, TablesHaveOneRowPerEntryAndMarkMissingFigures) {
  const Trajectory long_gt = unstamped(straightLine(300, 1.0));
  const Trajectory short_gt = unstamped(straightLine(20, 1.0));
  std::vector<NamedEvaluation> rows = {
      {"04", evaluateTrajectory(long_gt, unstamped(straightLine(300, 1.01)))},
      {"short, odd", evaluateTrajectory(short_gt, short_gt)}};

  const std::string csv = csvTable(rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "name,poses,ape_rmse,rpe_trans_rmse,rpe_rot_rmse,t_err_pct,r_err_deg_per_100m");
  EXPECT_NE(csv.find("\n04,300,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n\"short, odd\",20,0,0,0,,\n"), std::string::npos) << csv;

  const std::string markdown = markdownTable(rows);
  EXPECT_NE(markdown.find("| 04 | 300 |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| n/a | n/a |"), std::string::npos) << markdown;
  EXPECT_EQ(std::count(markdown.begin(), markdown.end(), '\n'), 4);
}

TEST(BatchList, ParsesNamesAndResolvesRelativePaths) {
  const std::vector<BatchEntry> entries =
      parseBatchList("# name gt est\n\n00 gt/00.txt est/00.txt\n  04 /abs/04.txt est/04.txt  \n",
                     "list.txt", "/data");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].name, "00");
  EXPECT_EQ(entries[0].ground_truth, fs::path("/data/gt/00.txt"));
  EXPECT_EQ(entries[1].ground_truth, fs::path("/abs/04.txt"));
  EXPECT_EQ(entries[1].estimate, fs::path("/data/est/04.txt"));
}

TEST(BatchList, BadLinesNameTheFileAndLine) {
  try {
    parseBatchList("00 a b\n01 only-two\n", "list.txt", ".");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), "list.txt");
    EXPECT_EQ(e.place(), "line 2");
  }
  EXPECT_THROW(parseBatchList("00 a b\n00 c d\n", "list.txt", "."), DataError);
  EXPECT_THROW(parseBatchList("# nothing\n", "list.txt", "."), DataError);
}

// The reader is io's; these check that what reaches the metrics is never a silently
// repaired trajectory.
class TrajectoryFiles : public ::testing::Test {
 protected:
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path path = folder_ / name;
    std::ofstream(path) << text;
    return path;
  }
  ScratchDir folder_;
};

TEST_F(TrajectoryFiles, NonOrthonormalRotationIsADataError) {
  const fs::path path = write("bad.txt",
                              "1 0 0 0 0 1 0 0 0 0 1 0\n"
                              "1 0.2 0 1 0 1 0 0 0 0 1 0\n");
  try {
    readTrajectory(path);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.place(), "line 2");
  }
}

TEST_F(TrajectoryFiles, EmptyFileIsADataError) {
  EXPECT_THROW(readTrajectory(write("empty.txt", "")), DataError);
}

}  // namespace
}  // namespace pidloc::eval
