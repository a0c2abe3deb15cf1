// The training loop: checkpoints, --resume equal to an uninterrupted run, fingerprint check on
// resume, and the evaluation loop on a tiny on-disk layout.
#include "pidloc/frontend/training/trainer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/training/frame_loader.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/point_cloud.h"
#include "tests/pidloc/mini_layout.h"
#include "tests/pidloc/tiny.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;

PidlocConfig trainConfig(const fs::path& root, const fs::path& out, int epochs,
                         const std::string& branches = "PID") {
  PidlocConfig c = testing::tinyConfig(branches);
  c.data.root = root.string();
  c.data.tile_metres_per_pixel = 0.5;
  c.train.out = out.string();
  c.train.batch_size = 1;
  c.train.epochs = epochs;
  c.train.checkpoint_every = 1;
  c.train.log_every = 1;
  c.train.colour_jitter = 0.5;  // resume must reproduce the augmentation too
  return c;
}

// A frame that cannot be a sample is skipped and counted, not the end of the run; a split in
// which no frame can be one is still an error.
TEST(PidlocTrainer, AFrameWithNoPointInViewIsSkippedNotFatal) {
  testing::MiniLayout layout("skip");
  const fs::path scan = layout.root / "raw_data" / layout.entry.date / layout.entry.drive /
                        "velodyne_points" / "data" / "0000000001.bin";
  PointCloud behind;  // every point behind the car: none in camera 2's view
  for (int i = 0; i < 40; ++i) behind.points.emplace_back(-5.0f - float(i), 0.3f, 0.0f);
  behind.reflectance.assign(behind.points.size(), 0.5f);
  writeVelodyneScan(scan, behind);
  const TrainSummary summary = trainPidloc(trainConfig(layout.root, layout.root / "run", 2), false);
  EXPECT_EQ(summary.steps, 4);
  EXPECT_EQ(summary.skipped_frames, 1u);

  const fs::path first = layout.root / "raw_data" / layout.entry.date / layout.entry.drive /
                         "velodyne_points" / "data" / "0000000000.bin";
  writeVelodyneScan(first, behind);
  EXPECT_THROW(trainPidloc(trainConfig(layout.root, layout.root / "run2", 1), false), DataError);
}

// train.init_from starts a run of another configuration from a finished one; a start that
// cannot be read stops the run before anything is written.
TEST(PidlocTrainer, InitFromStartsANewConfigurationFromAFinishedRun) {
  testing::MiniLayout layout("init");
  const fs::path pid = layout.root / "pid", p = layout.root / "p", bad = layout.root / "bad";
  ASSERT_EQ(trainPidloc(trainConfig(layout.root, pid, 1), false).steps, 2);
  PidlocConfig p_only = trainConfig(layout.root, p, 1, "P");
  p_only.train.init_from = (pid / "model.pt").string();
  EXPECT_EQ(trainPidloc(p_only, false).steps, 2);
  EXPECT_EQ(PidlocLocalizer::load(p / "model.pt").config().network.branches, "P");

  p_only.train.out = bad.string();
  p_only.train.init_from = (layout.root / "missing.pt").string();
  EXPECT_THROW(trainPidloc(p_only, false), DataError);
  EXPECT_FALSE(fs::exists(bad));
}

TEST(PidlocTrainer, ResumeContinuesExactlyLikeAnUninterruptedRun) {
  testing::MiniLayout layout("train");
  const fs::path a = layout.root / "run_a", b = layout.root / "run_b";
  const TrainSummary full = trainPidloc(trainConfig(layout.root, a, 2), false);
  EXPECT_EQ(full.steps, 4);
  EXPECT_TRUE(fs::exists(a / "last.pt"));
  EXPECT_TRUE(fs::exists(a / "model.pt"));
  EXPECT_TRUE(fs::exists(a / "train_log.csv"));
  // No temporary files left beside the checkpoints.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(a)) files += e.is_regular_file();
  EXPECT_EQ(files, 3u);

  EXPECT_EQ(trainPidloc(trainConfig(layout.root, b, 1), false).steps, 2);
  EXPECT_EQ(trainPidloc(trainConfig(layout.root, b, 2), true).steps, 4);
  const PidlocLocalizer la = PidlocLocalizer::load(a / "model.pt");
  const PidlocLocalizer lb = PidlocLocalizer::load(b / "model.pt");
  const PidlocFrame f = testing::tinyFrame(la.config(), 41);
  EXPECT_DOUBLE_EQ(la.localize(f).pose.x, lb.localize(f).pose.x);
  EXPECT_DOUBLE_EQ(la.localize(f).pose.yaw, lb.localize(f).pose.yaw);

  // Resuming into another configuration is refused.
  EXPECT_THROW(trainPidloc(trainConfig(layout.root, b, 3, "P"), true), DataError);

  const LocalizationMetrics m = evaluatePidloc(la, layout.root, "test2");
  EXPECT_EQ(m.samples, 1u);
  // The metrics are the model's own error on that frame, as localizing it by hand gives.
  const PidlocFrame test_frame = CrossViewFrames(layout.root, "test2", la.config().data).load(0);
  const Pose2 estimate = la.localize(test_frame).pose;
  const Pose2& truth = test_frame.ground_truth;
  EXPECT_NEAR(m.position_median, (estimate.translation() - truth.translation()).norm(), 1e-6);
  EXPECT_NEAR(m.yaw_median, std::abs(wrapAngle(estimate.yaw - truth.yaw)) * 180.0 / M_PI, 1e-6);
  EXPECT_THROW(evaluatePidloc(la, layout.root, "test1"), DataError);  // no such split
}

// The configurations of a two-stage cascade's tiny models: PID first, P-only after it, seeded
// apart so that the second stage moves the first's estimate.
std::pair<PidlocConfig, PidlocConfig> twoStageConfigs(std::uint64_t first_seed) {
  PidlocConfig first = testing::tinyConfig();
  first.train.seed = first_seed;
  PidlocConfig second = testing::tinyConfig("P");
  second.train.seed = first_seed + 1;
  return {first, second};
}

// A cascade's second stage runs on the frame made again around the first stage's estimate, so
// its figures are exactly that model's on that frame, measured against the first start.
TEST(PidlocEvaluation, ACascadeStartsEachStageFromTheEstimateBeforeIt) {
  testing::MiniLayout layout("cascade");
  auto [first_config, second_config] = twoStageConfigs(3);
  second_config.data.num_points = 12;  // each stage reads frames in its own configuration
  const PidlocLocalizer first(first_config), second(second_config);

  // One stage is the model on the split's frame.
  const PidlocFrame start = CrossViewFrames(layout.root, "test2", first.config().data).load(0);
  const Pose2 estimate = first.localize(start).pose;
  const std::vector<FrameError> one = evaluatePidlocCascade({&first}, layout.root, "test2").errors;
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].position_m, frameError(estimate, start.ground_truth, 0.0).position_m, 1e-9);

  const CascadeEvaluation cascade = evaluatePidlocCascade({&first, &second}, layout.root, "test2");
  const std::vector<FrameError>& two = cascade.errors;
  ASSERT_EQ(two.size(), 1u);
  EXPECT_EQ(cascade.stopped_off_map, 0u);
  const Pose2 offset{estimate.x - start.ground_truth.x, estimate.y - start.ground_truth.y,
                     wrapAngle(estimate.yaw - start.ground_truth.yaw)};
  const PidlocFrame again =
      CrossViewFrames(layout.root, "test2", second.config().data).load(0, offset);
  EXPECT_EQ(again.points_camera.size(), 12u);
  // The second stage starts where the first ended, relative to the truth.
  EXPECT_NEAR(again.initial.x - again.ground_truth.x, estimate.x - start.ground_truth.x, 1e-9);
  EXPECT_NEAR(again.initial.y - again.ground_truth.y, estimate.y - start.ground_truth.y, 1e-9);
  EXPECT_NEAR(again.initial.yaw, estimate.yaw, 1e-9);
  const FrameError expected = frameError(second.localize(again).pose, again.ground_truth, 0.0);
  EXPECT_NEAR(two[0].position_m, expected.position_m, 1e-9);
  EXPECT_NEAR(two[0].yaw_deg, expected.yaw_deg, 1e-9);
  EXPECT_GT(std::abs(two[0].position_m - one[0].position_m), 1e-6) << "the second stage moved";
  // The start is still the split's: the refinement figures compare with where the cascade began.
  ASSERT_TRUE(two[0].refinement && one[0].refinement);
  EXPECT_NEAR((two[0].refinement->start_error - one[0].refinement->start_error).norm(), 0.0, 1e-9);
  EXPECT_NEAR(two[0].refinement->start_yaw_error_deg, one[0].refinement->start_yaw_error_deg, 1e-9);
  EXPECT_THROW(evaluatePidlocCascade({}, layout.root, "test2"), std::invalid_argument);
}

TEST(PidlocEvaluation, AStartSearchRunsTheFirstModelFromEveryStartAndTakesTheMostAgreed) {
  testing::MiniLayout layout("search");
  const auto [first_config, second_config] = twoStageConfigs(5);
  const PidlocLocalizer first(first_config), second(second_config);
  const CrossViewFrames frames(layout.root, "test2", first.config().data);
  const PidlocFrame own = frames.load(0);

  // A wide agreement: every estimate agrees with every other, so the tie keeps the first (the
  // split's own start's).
  const StartSearch search{{3.0}, 3, 1e6};
  const CascadeEvaluation cascade =
      evaluatePidlocCascade({&first, &second}, layout.root, "test2", 0, "", search);
  ASSERT_EQ(cascade.searches.size(), 1u);
  const StartSearchRecord& record = cascade.searches[0];
  const std::vector<Pose2> starts = searchStarts(search, own.initial);
  ASSERT_EQ(record.starts.size(), starts.size()) << "the mini map holds every start's tile";
  ASSERT_EQ(record.estimates.size(), starts.size());
  for (std::size_t k = 0; k < starts.size(); ++k) {
    // Each start is tried on its own frame, made around it as the split's start is.
    const Pose2 offset{starts[k].x - own.ground_truth.x, starts[k].y - own.ground_truth.y,
                       wrapAngle(starts[k].yaw - own.ground_truth.yaw)};
    EXPECT_NEAR(record.starts[k].x, offset.x, 1e-9) << k;
    EXPECT_NEAR(record.starts[k].y, offset.y, 1e-9) << k;
    const PidlocFrame from_k = frames.load(0, offset);
    const Pose2 estimate = first.localize(from_k).pose;
    EXPECT_NEAR(record.estimates[k].x, estimate.x - from_k.ground_truth.x, 1e-9) << k;
    EXPECT_NEAR(record.estimates[k].y, estimate.y - from_k.ground_truth.y, 1e-9) << k;
  }
  EXPECT_EQ(record.choice.index, 0u);
  EXPECT_EQ(record.choice.agreeing, 4);
  // The chosen estimate goes on to the second stage: the same as the plain cascade here.
  const CascadeEvaluation plain = evaluatePidlocCascade({&first, &second}, layout.root, "test2");
  EXPECT_NEAR(cascade.errors[0].position_m, plain.errors[0].position_m, 1e-9);
  EXPECT_TRUE(plain.searches.empty());

  // A tight agreement: the choice is mostAgreedEstimate's over those same estimates, and with
  // one stage the frame's error is the chosen estimate's.
  const SearchChoice expected = mostAgreedEstimate(record.estimates, 0.5);
  const CascadeEvaluation tight =
      evaluatePidlocCascade({&first}, layout.root, "test2", 0, "", StartSearch{{3.0}, 3, 0.5});
  ASSERT_EQ(tight.searches.size(), 1u);
  EXPECT_EQ(tight.searches[0].choice.index, expected.index);
  const Pose2& chosen = record.estimates[expected.index];
  EXPECT_NEAR(tight.errors[0].position_m, std::hypot(chosen.x, chosen.y), 1e-9);
  EXPECT_THROW(evaluatePidlocCascade({&first}, layout.root, "test2", 0, "", StartSearch{{3.0}, 0}),
               std::invalid_argument);

  // Verification: the second stage runs from each distinct place of the search, on a frame made
  // around it, and the frame ends at the estimate of the candidate verifiedCandidate names.
  PidlocConfig verifier_config = second_config;
  verifier_config.network.covariance_head = "diagonal";
  const PidlocLocalizer verifier(verifier_config);
  const CascadeEvaluation verified = evaluatePidlocCascade(
      {&first, &verifier}, layout.root, "test2", 0, "", StartSearch{{3.0}, 3, 0.5, 3, 0.0});
  ASSERT_EQ(verified.searches.size(), 1u);
  const StartSearchRecord& v = verified.searches[0];
  const std::vector<SearchChoice> places = distinctCandidates(v.estimates, 0.5, 0.0, 3);
  ASSERT_EQ(v.candidates.size(), 3u) << "four estimates from four starts, none equal";
  const CrossViewFrames verifier_frames(layout.root, "test2", verifier.config().data);
  for (std::size_t k = 0; k < places.size(); ++k) {
    EXPECT_EQ(v.candidates[k].choice.index, places[k].index) << k;
    const PidlocFrame at = verifier_frames.load(0, v.estimates[places[k].index]);
    const PidlocResult from_place = verifier.localize(at);
    EXPECT_NEAR(v.candidates[k].refined.x, from_place.pose.x - at.ground_truth.x, 1e-9) << k;
    EXPECT_NEAR(v.candidates[k].refined.y, from_place.pose.y - at.ground_truth.y, 1e-9) << k;
    ASSERT_TRUE(v.candidates[k].covariance.has_value());
    EXPECT_TRUE(v.candidates[k].covariance->isApprox(*from_place.covariance, 1e-9)) << k;
  }
  EXPECT_EQ(v.verified, verifiedCandidate(v.candidates, 2.0));
  EXPECT_EQ(v.choice.index, v.candidates[v.verified].choice.index);
  const Pose2& won = v.candidates[v.verified].refined;
  EXPECT_NEAR(verified.errors[0].position_m, std::hypot(won.x, won.y), 1e-9);
  ASSERT_TRUE(verified.errors[0].nees.has_value()) << "the verified estimate keeps its covariance";
  // One candidate is the search without verification.
  const CascadeEvaluation unverified = evaluatePidlocCascade(
      {&first, &verifier}, layout.root, "test2", 0, "", StartSearch{{3.0}, 3, 0.5});
  EXPECT_TRUE(unverified.searches[0].candidates.empty());
  const Pose2& first_place = v.candidates[0].refined;
  EXPECT_NEAR(unverified.errors[0].position_m, std::hypot(first_place.x, first_place.y), 1e-9);

  // Starts on a circle far beyond the drive's map cut no tile: they are not tried, and the split's
  // own start decides alone.
  ASSERT_FALSE(frames.mapCovers(0, Pose2{1e4, 0.0, 0.0}));
  const CascadeEvaluation beyond =
      evaluatePidlocCascade({&first}, layout.root, "test2", 0, "", StartSearch{{1e4}, 3, 1.0});
  ASSERT_EQ(beyond.searches.size(), 1u);
  EXPECT_EQ(beyond.searches[0].starts.size(), 1u);
  EXPECT_EQ(beyond.searches[0].choice.index, 0u);
  EXPECT_NEAR(beyond.errors[0].position_m,
              frameError(first.localize(own).pose, own.ground_truth, 0.0).position_m, 1e-9);
}

}  // namespace
}  // namespace pidloc
