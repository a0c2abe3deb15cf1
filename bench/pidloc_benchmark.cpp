// One frame's PIDLoc inference (features of both images, 3 levels x 5 iterations) with the
// CPU configuration (configs/pidloc_cpu.yaml) on synthetic inputs of the KITTI sizes.
#include <benchmark/benchmark.h>

#include <random>

#include "frontend/pidloc/frame_loader.h"
#include "frontend/pidloc/localizer.h"

namespace {
using namespace pidloc;

// KITTI-size camera image and tile, and a scan's worth of camera-frame points.
struct SyntheticInputs {
  cv::Mat ground = cv::Mat(375, 1242, CV_8UC3), sat = cv::Mat(512, 512, CV_8UC3);
  std::vector<Eigen::Vector3f> points;
  Eigen::Matrix3d K;
  Eigen::Isometry3d cam_to_vehicle = Eigen::Isometry3d::Identity();

  SyntheticInputs() {
    cv::randu(ground, 0, 255);
    cv::randu(sat, 0, 255);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<float> depth(3.0f, 50.0f), s(-0.45f, 0.45f);
    for (int i = 0; i < 20000; ++i) {
      const float z = depth(rng);
      points.emplace_back(s(rng) * z * 2.0f, s(rng) * z * 0.5f, z);
    }
    K << 721.5, 0, 609.6, 0, 721.5, 172.9, 0, 0, 1;
    cam_to_vehicle.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  }
  PidlocFrame frame(const PidlocConfig& c) const {
    PidlocFrame f =
        makeFrame(c.data, ground, sat, points, K, cam_to_vehicle, 0.19583, "<bench>", 1);
    f.initial = {5.0, -3.0, 0.4};
    return f;
  }
};

void BM_PidlocInference(benchmark::State& state, const std::string& branches) {
  PidlocConfig c = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  c.network.branches = branches;
  c.train.threads = int(state.range(0));
  const PidlocLocalizer localizer(c);
  const PidlocFrame frame = SyntheticInputs().frame(c);
  for (auto _ : state) benchmark::DoNotOptimize(localizer.localize(frame).pose.x);
  state.counters["params"] = double(localizer.parameterCount());
}

// Field-of-view filter, sampling and image resizing of one frame (data side of inference).
void BM_PidlocFramePreparation(benchmark::State& state) {
  const PidlocConfig c = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  const SyntheticInputs inputs;
  for (auto _ : state) benchmark::DoNotOptimize(inputs.frame(c).points_camera.size());
}

}  // namespace

BENCHMARK_CAPTURE(BM_PidlocInference, PID, std::string("PID"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PidlocInference, P, std::string("P"))->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PidlocFramePreparation)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
