// Full KITTI 00 (3.7 km): simulated drifting odometry vs the sliding-window fusion with 1.5 m /
// 1.5 deg fixes every 10 m, clean and with 20 % gross outliers, over several seeds; the batch
// smoother on the same data.
//
//   build-backend/bench/kitti_fusion_report [path/to/poses/00.txt]

#include <chrono>
#include <cstdio>

#include "pidloc/backend/batch_optimizer.h"
#include "support/fusion_simulation.h"

using namespace pidloc;

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : fusion_sim::kittiPosesPath(PIDLOC_SHARED_DATA, "00");
  const std::vector<Pose3> truth = fusion_sim::loadKittiPoses(path);
  const size_t n = truth.size(), half = n / 2;
  std::printf("%s: %zu poses. Horizontal (x, y) ATE RMSE in metres unless marked 3-D.\n",
              path.c_str(), n);
  std::printf("%4s %7s %8s | %8s %8s %7s %7s %7s | %8s %7s %7s | %6s %6s | %7s\n", "seed", "t_err%",
              "r_err", "odometry", "fused", "1st", "2nd", "3-D", "outlier", "change", "accOut",
              "NEES6", "NEES3", "batch");
  for (unsigned seed : {7u, 1u, 2u, 3u, 4u}) {
    fusion_sim::SimulationConfig clean;
    clean.seed = seed;
    const auto frames = fusion_sim::simulate(truth, clean);
    const auto odometry = fusion_sim::deadReckoning(truth[0], frames);
    const auto start = std::chrono::steady_clock::now();
    const fusion_sim::FusionRun fused = fusion_sim::runFusion(truth, frames);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fusion_sim::SimulationConfig dirty = clean;
    dirty.outlier_fraction = 0.2;
    const auto dirty_frames = fusion_sim::simulate(truth, dirty);
    const fusion_sim::FusionRun robust = fusion_sim::runFusion(truth, dirty_frames);

    PoseGraph graph;
    const auto dirty_odometry = fusion_sim::deadReckoning(truth[0], dirty_frames);
    for (size_t i = 0; i < n; ++i) graph.poses[i] = dirty_odometry[i];
    graph.priors.push_back({0, truth[0], fusion_sim::initialCovariance()});
    for (size_t i = 1; i < n; ++i) {
      graph.relatives.push_back(
          {Key(i - 1), Key(i), dirty_frames[i].odometry, dirty_frames[i].odometry_covariance});
      if (dirty_frames[i].fix) {
        graph.absolutes.push_back(
            {Key(i), dirty_frames[i].fix->pose, dirty_frames[i].fix->covariance});
      }
    }
    const BatchResult batch = optimizeBatch(graph);
    std::vector<Pose3> batch_poses;
    for (const auto& [key, pose] : batch.poses) batch_poses.push_back(pose);

    const fusion_sim::KittiSegmentError drift = fusion_sim::kittiSegmentError(truth, odometry);
    const double fused_ate = fusion_sim::ateRmse(truth, fused.online, 0, n, true);
    const double robust_ate = fusion_sim::ateRmse(truth, robust.online, 0, n, true);
    std::printf(
        "%4u %7.2f %8.4f | %8.2f %8.3f %7.3f %7.3f %7.3f | %8.3f %+6.1f%% %3d/%-3d | %6.2f %6.2f "
        "| %7.3f   (fusion %.2f s, %.2f ms/frame)\n",
        seed, drift.translation_percent, drift.rotation_deg_per_m,
        fusion_sim::ateRmse(truth, odometry, 0, n, true), fused_ate,
        fusion_sim::ateRmse(truth, fused.online, 0, half, true),
        fusion_sim::ateRmse(truth, fused.online, half, n, true),
        fusion_sim::ateRmse(truth, fused.online), robust_ate,
        100.0 * (robust_ate / fused_ate - 1.0), robust.outliers_accepted, robust.outliers,
        fused.nees(), fused.neesPlanar(), fusion_sim::ateRmse(truth, batch_poses, 0, n, true),
        seconds, 1e3 * seconds / n);
  }
  std::printf(
      "fused: online estimate of each frame right after its update; 1st/2nd: halves of the "
      "drive;\noutlier: fused with 20%% of fixes 30 m off (change vs clean, outliers "
      "accepted/total);\nNEES6 / NEES3: 6-DoF and (x, y, yaw) NEES of the reported marginal "
      "covariance at keyframes;\nbatch: offline pose graph on the outlier data.\n");
  return 0;
}
