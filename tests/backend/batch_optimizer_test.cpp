#include "pidloc/backend/batch_optimizer.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "support/fusion_simulation.h"

namespace pidloc {
namespace {

// Offline smoothing over the whole of KITTI 00 with 20 % gross outliers.
TEST(BatchOptimizer, SmoothsAWholeTrajectoryAndRejectsOutliers) {
  const auto truth =
      fusion_sim::loadKittiPoses(fusion_sim::kittiPosesPath(PIDLOC_SHARED_DATA, "00"));
  fusion_sim::SimulationConfig config;
  config.outlier_fraction = 0.2;
  const auto frames = fusion_sim::simulate(truth, config);
  const auto odometry = fusion_sim::deadReckoning(truth[0], frames);
  PoseGraph graph;
  for (size_t i = 0; i < truth.size(); ++i) graph.poses[i] = odometry[i];
  graph.priors.push_back({0, truth[0], fusion_sim::initialCovariance()});
  int outliers = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    graph.relatives.push_back(
        {Key(i - 1), Key(i), frames[i].odometry, frames[i].odometry_covariance});
    if (frames[i].fix) {
      graph.absolutes.push_back({Key(i), frames[i].fix->pose, frames[i].fix->covariance});
      outliers += frames[i].fix_is_outlier;
    }
  }
  const BatchResult result = optimizeBatch(graph);
  ASSERT_TRUE(result.usable);
  std::vector<Pose3> smoothed;
  for (const auto& [key, pose] : result.poses) smoothed.push_back(pose);
  const double odometry_ate = fusion_sim::ateRmse(truth, odometry, 0, truth.size(), true);
  const double batch_ate = fusion_sim::ateRmse(truth, smoothed, 0, truth.size(), true);
  std::printf(
      "batch, %zu frames: horizontal ATE odometry %.2f m, batch %.3f m; rejected %d "
      "fixes (%d outliers among %zu)\n",
      truth.size(), odometry_ate, batch_ate, result.absolute_rejected, outliers,
      graph.absolutes.size());
  EXPECT_LT(batch_ate * 10.0, odometry_ate);
  EXPECT_LT(batch_ate, 1.0);
  EXPECT_GE(result.absolute_rejected, outliers);
  EXPECT_LE(result.absolute_rejected, outliers + 5);
}

TEST(BatchOptimizer, RejectsAGraphNamingAnUnknownPose) {
  PoseGraph graph;
  graph.poses[0] = Pose3::Identity();
  graph.relatives.push_back({0, 7, Pose3::Identity(), Matrix6d::Identity()});
  EXPECT_THROW(optimizeBatch(graph), std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
