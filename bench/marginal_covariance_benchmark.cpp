// poseMarginalCovariance (factors/marginal_covariance.h) of the last pose of a chain of N poses
// whose first pose is held constant (the gauge of a graph with no prior), with that constant
// block in the list of pose blocks and without it. Both give the same covariance; a constant
// block that reached the factorization would make the Hessian singular.
//
// Run each case in a process of its own: glibc keeps the heap that a dense fallback grew, which
// spares whatever runs after it the page faults of fresh allocations and makes it look faster.
//
//   build-factors/bench/marginal_covariance_benchmark --benchmark_filter='Listed/200$'
//       --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// and the same for Listed/50, LeftOut/50 and LeftOut/200.

#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/add_factor.h"
#include "pidloc/factors/marginal_covariance.h"
#include "pidloc/factors/pose_manifold.h"
#include "pidloc/factors/relative_pose_factor.h"

namespace {

using namespace pidloc;

// A gently turning chain of odometry with a fix every tenth pose.
class Chain {
 public:
  explicit Chain(int poses) : x_(poses) {
    const Pose3 step = toPose3({1.0, 0.0, 0.01});
    const Matrix6d odometry =
        (Vector6d() << 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 4e-6).finished().asDiagonal();
    Pose3 pose = Pose3::Identity();
    for (int k = 0; k < poses; ++k) {
      poseToParameters(pose, x_[k].data());
      problem_.AddParameterBlock(x_[k].data(), kPoseAmbientSize, new PoseManifold);
      if (k > 0) {
        addFactor(&problem_, std::make_unique<RelativePoseFactor>(step, odometry), x_[k - 1].data(),
                  x_[k].data());
      }
      if (k % 10 == 9) {
        addFactor(
            &problem_,
            std::make_unique<AbsolutePoseFactor>(
                toPose2(pose), Eigen::Vector3d(2.25, 2.25, 7e-4).asDiagonal().toDenseMatrix()),
            x_[k].data());
      }
      pose = pose * step;
    }
    problem_.SetParameterBlockConstant(x_[0].data());
  }
  ceres::Problem* problem() { return &problem_; }
  std::vector<double*> blocks(int first) {
    std::vector<double*> out;
    for (std::size_t k = first; k < x_.size(); ++k) out.push_back(x_[k].data());
    return out;
  }

 private:
  std::vector<std::array<double, kPoseAmbientSize>> x_;
  ceres::Problem problem_;
};

void marginalOfTheLastPose(benchmark::State& state, int first_listed) {
  Chain chain(static_cast<int>(state.range(0)));
  const std::vector<double*> blocks = chain.blocks(first_listed);
  for (auto _ : state) {
    Matrix6d covariance = poseMarginalCovariance(chain.problem(), blocks, blocks.size() - 1);
    benchmark::DoNotOptimize(covariance);
  }
}

void constantFirstPoseListed(benchmark::State& state) {
  marginalOfTheLastPose(state, 0);
}
void constantFirstPoseLeftOut(benchmark::State& state) {
  marginalOfTheLastPose(state, 1);
}

}  // namespace

BENCHMARK(constantFirstPoseListed)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(constantFirstPoseLeftOut)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
