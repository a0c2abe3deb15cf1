// One frame's PIDLoc inference (features of both images, 3 levels x 5 iterations) and one
// training step (batch of 4: forward, backward, Adam) with the CPU configuration
// (configs/pidloc_cpu.yaml) on synthetic inputs of the KITTI sizes.
//
// Like the pidloc program, it keeps freed memory in the process (io/process_memory.h);
// PIDLOC_KEEP_FREED_MEMORY=0 runs it with glibc's defaults, for the comparison.
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <random>

#include "pidloc/frontend/pidloc/frame.h"
#include "pidloc/frontend/pidloc/internal/network.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/training/internal/losses.h"
#include "pidloc/io/process_memory.h"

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

// One optimisation step of `pidloc train` on a batch of four frames.
void BM_PidlocTrainingStep(benchmark::State& state, const std::string& branches) {
  PidlocConfig c = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  c.network.branches = branches;
  torch::set_num_threads(1);
  torch::manual_seed(1);
  net::PidlocNet model(c);
  model->train();
  torch::optim::Adam optimizer(model->parameters(),
                               torch::optim::AdamOptions(c.train.learning_rate));
  const SyntheticInputs inputs;
  const net::FrameBatch batch = net::collate(std::vector<PidlocFrame>(4, inputs.frame(c)));
  for (auto _ : state) {
    optimizer.zero_grad();
    torch::Tensor loss = net::pidlocLoss(model->forward(batch), batch.ground_truth, 1.0);
    loss.backward();
    optimizer.step();
    benchmark::DoNotOptimize(loss.item<double>());
  }
  state.counters["samples/s"] =
      benchmark::Counter(4.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_PidlocInference, PID, std::string("PID"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PidlocInference, P, std::string("P"))->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PidlocTrainingStep, PID, std::string("PID"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PidlocTrainingStep, P, std::string("P"))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PidlocFramePreparation)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  const bool kept = keepFreedMemoryInProcess();
  spdlog::info("freed memory kept in the process: {}", kept ? "yes" : "no (glibc defaults)");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
