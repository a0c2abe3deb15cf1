// The smoother on the real KITTI 00 ground-truth trajectory (3.7 km) with simulated drifting
// odometry (~0.8 % / ~0.003 deg/m, KITTI devkit metric) and 1.5 m / 1.5 deg absolute fixes every
// 10 m. ATE is horizontal (x, y): the fixes observe x, y and yaw; z is odometry's alone (the 3-D
// figure is printed too). bench/kitti_fusion_report prints the same figures over several seeds.

#include <gtest/gtest.h>

#include <cstdio>

#include "support/fusion_simulation.h"

namespace pidloc {
namespace {

class KittiFusion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    truth_ = new std::vector<Pose3>(
        fusion_sim::loadKittiPoses(fusion_sim::kittiPosesPath(PIDLOC_SHARED_DATA, "00")));
  }
  static void TearDownTestSuite() { delete truth_; }
  static std::vector<Pose3>* truth_;
};
std::vector<Pose3>* KittiFusion::truth_ = nullptr;

TEST_F(KittiFusion, FixesRemoveTheDriftOutliersBarelyMatterAndCovarianceIsConsistent) {
  const std::vector<Pose3>& truth = *truth_;
  ASSERT_EQ(truth.size(), 4541u);
  const fusion_sim::SimulationConfig clean;
  const auto frames = fusion_sim::simulate(truth, clean);
  const auto odometry = fusion_sim::deadReckoning(truth[0], frames);
  const fusion_sim::FusionRun fused = fusion_sim::runFusion(truth, frames);

  fusion_sim::SimulationConfig dirty = clean;
  dirty.outlier_fraction = 0.2;
  const fusion_sim::FusionRun robust =
      fusion_sim::runFusion(truth, fusion_sim::simulate(truth, dirty));

  const size_t n = truth.size(), half = n / 2;
  const double odometry_ate = fusion_sim::ateRmse(truth, odometry, 0, n, true);
  const double odometry_second = fusion_sim::ateRmse(truth, odometry, half, n, true);
  const double fused_ate = fusion_sim::ateRmse(truth, fused.online, 0, n, true);
  const double fused_first = fusion_sim::ateRmse(truth, fused.online, 0, half, true);
  const double fused_second = fusion_sim::ateRmse(truth, fused.online, half, n, true);
  const double robust_ate = fusion_sim::ateRmse(truth, robust.online, 0, n, true);
  const fusion_sim::KittiSegmentError drift = fusion_sim::kittiSegmentError(truth, odometry);
  std::printf(
      "KITTI 00 (%zu frames), odometry t_err %.2f %% r_err %.4f deg/m\n"
      "  horizontal ATE RMSE: odometry %.2f m, fused %.3f m (first half %.3f, second half %.3f)\n"
      "  3-D ATE RMSE: odometry %.2f m, fused %.3f m\n"
      "  20%% outliers (30 m): fused %.3f m (%+.1f %% vs clean), %d/%d outliers and %d/%d fixes "
      "accepted\n"
      "  NEES 6-DoF %.2f (dim 6), x-y-yaw %.2f (dim 3), over %d keyframes\n",
      n, drift.translation_percent, drift.rotation_deg_per_m, odometry_ate, fused_ate, fused_first,
      fused_second, fusion_sim::ateRmse(truth, odometry), fusion_sim::ateRmse(truth, fused.online),
      robust_ate, 100.0 * (robust_ate / fused_ate - 1.0), robust.outliers_accepted, robust.outliers,
      robust.fixes_accepted, robust.fixes, fused.nees(), fused.neesPlanar(), fused.nees_count);

  EXPECT_LT(fused_ate * 10.0, odometry_ate);
  // Not growing with distance: odometry's error grows, the fused one stays put.
  EXPECT_LT(fused_second, 2.0 * fused_first);
  EXPECT_LT(fused_second * 10.0, odometry_second);
  EXPECT_LT(robust_ate, 1.1 * fused_ate);
  EXPECT_GT(fused.nees(), 3.0);
  EXPECT_LT(fused.nees(), 12.0);
  EXPECT_GT(fused.neesPlanar(), 1.5);
  EXPECT_LT(fused.neesPlanar(), 6.0);
}

}  // namespace
}  // namespace pidloc
