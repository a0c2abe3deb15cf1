// One KeyframeSmoother update (new keyframe + solve + marginal covariance + marginalization)
// at window sizes 10, 20, 40, 80, for the dense and the sparse normal-Cholesky solvers.
//
//   build-backend/bench/smoother_benchmark --benchmark_min_time=1

#include <benchmark/benchmark.h>

#include <random>

#include "pidloc/backend/keyframe_smoother.h"

namespace {

using namespace pidloc;

// A gently curving drive, one keyframe per frame, a fix every 10th frame.
class Drive {
 public:
  Pose3 step(Key k) const {
    return toPose3({1.2, 0.0, 0.02 * std::sin(0.01 * static_cast<double>(k))});
  }
  Matrix6d covariance() const {
    return (Vector6d() << 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 4e-6).finished().asDiagonal();
  }
  std::optional<AbsoluteMeasurement> fix(Key k, const Pose3& truth) {
    if (k % 10 != 0) return std::nullopt;
    AbsoluteMeasurement m;
    const Pose2 t = toPose2(truth);
    m.pose = {t.x + 1.5 * normal_(rng_), t.y + 1.5 * normal_(rng_), t.yaw + 0.026 * normal_(rng_)};
    m.covariance = Eigen::Vector3d(2.25, 2.25, 6.9e-4).asDiagonal();
    return m;
  }

 private:
  std::mt19937 rng_{3};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

void windowUpdate(benchmark::State& state, ceres::LinearSolverType solver) {
  SmootherConfig config;
  config.window.window_size = static_cast<int>(state.range(0));
  config.keyframe_distance_m = 1.0;
  config.window.linear_solver = solver;
  KeyframeSmoother smoother(config);
  smoother.initialize(0, Pose3::Identity(), Matrix6d::Identity() * 1e-4);
  Drive drive;
  Pose3 truth = Pose3::Identity();
  Key k = 0;
  auto next = [&] {
    ++k;
    truth = truth * drive.step(k);
    return smoother.addFrame(k, drive.step(k), drive.covariance(), drive.fix(k, truth));
  };
  for (int i = 0; i < 2 * config.window.window_size; ++i) next();  // fill the window first
  for (auto _ : state) {
    SmootherUpdate u = next();
    benchmark::DoNotOptimize(u);
  }
  state.SetLabel(solver == ceres::DENSE_NORMAL_CHOLESKY ? "dense" : "sparse");
}

void denseNormalCholesky(benchmark::State& state) {
  windowUpdate(state, ceres::DENSE_NORMAL_CHOLESKY);
}
void sparseNormalCholesky(benchmark::State& state) {
  windowUpdate(state, ceres::SPARSE_NORMAL_CHOLESKY);
}

}  // namespace

BENCHMARK(denseNormalCholesky)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(sparseNormalCholesky)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
