// One frame's PIDLoc inference (features of both images, 3 levels x 5 iterations) with the
// CPU configuration (configs/pidloc_cpu.yaml) on synthetic inputs of the KITTI sizes.
#include <benchmark/benchmark.h>

#include <random>

#include "frontend/pidloc/frame_loader.h"
#include "frontend/pidloc/localizer.h"

namespace {
using namespace pidloc;

PidlocFrame syntheticFrame(const PidlocConfig& c) {
  cv::Mat ground(375, 1242, CV_8UC3), sat(512, 512, CV_8UC3);
  cv::randu(ground, 0, 255);
  cv::randu(sat, 0, 255);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> depth(3.0f, 50.0f), s(-0.45f, 0.45f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20000; ++i) {
    const float z = depth(rng);
    pts.emplace_back(s(rng) * z * 2.0f, s(rng) * z * 0.5f, z);
  }
  Eigen::Matrix3d K;
  K << 721.5, 0, 609.6, 0, 721.5, 172.9, 0, 0, 1;
  Eigen::Isometry3d cam_to_vehicle = Eigen::Isometry3d::Identity();
  cam_to_vehicle.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  PidlocFrame f = makeFrame(c.data, ground, sat, pts, K, cam_to_vehicle, 0.19583, "<bench>", 1);
  f.initial = {5.0, -3.0, 0.4};
  return f;
}

void BM_PidlocInference(benchmark::State& state, const std::string& branches) {
  PidlocConfig c = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  c.network.branches = branches;
  c.train.threads = int(state.range(0));
  const PidlocLocalizer localizer(c);
  const PidlocFrame frame = syntheticFrame(c);
  for (auto _ : state) benchmark::DoNotOptimize(localizer.localize(frame).pose.x);
  state.counters["params"] = double(localizer.parameterCount());
}

void BM_PidlocFrameLoad(benchmark::State& state) {
  const PidlocConfig c = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  for (auto _ : state) benchmark::DoNotOptimize(syntheticFrame(c).points_camera.size());
}

}  // namespace

BENCHMARK_CAPTURE(BM_PidlocInference, PID, std::string("PID"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PidlocInference, P, std::string("P"))->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PidlocFrameLoad)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
