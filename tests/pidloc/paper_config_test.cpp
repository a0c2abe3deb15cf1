// configs/pidloc_paper.yaml, the paper's network (VGG-16 U-Net, 512 px tiles, 5,000 points),
// trained for two steps on CPU from VGG-16 weights of torchvision's shapes
// that the test writes itself, as tools/export_vgg16.py writes ImageNet's: the paper-scale path
// runs here so that it cannot rot unnoticed. Its data is the pipeline fixture's simulated drive.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "pidloc/frontend/pidloc/internal/checkpoint.h"
#include "pidloc/frontend/pidloc/internal/network.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/training/trainer.h"
#include "pidloc/io/cross_view.h"
#include "tests/pipeline/pipeline_test_support.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

// torchvision's vgg16().features convolutions: (out, in) channels, in order.
const std::vector<std::pair<int, int>> kVggConvs = {
    {64, 3},    {64, 64},   {128, 64},  {128, 128}, {256, 128}, {256, 256}, {256, 256},
    {512, 256}, {512, 512}, {512, 512}, {512, 512}, {512, 512}, {512, 512}};

// He-initialised weights, named as tools/export_vgg16.py names them (features_<index>_weight).
std::vector<torch::Tensor> writeVggWeights(const fs::path& path) {
  torch::manual_seed(5);
  torch::serialize::OutputArchive archive;
  std::vector<torch::Tensor> weights;
  int index = 0;
  for (std::size_t k = 0; k < kVggConvs.size(); ++k) {
    const auto [out, in] = kVggConvs[k];
    const torch::Tensor w = torch::randn({out, in, 3, 3}) * std::sqrt(2.0 / (9.0 * in));
    archive.write("features_" + std::to_string(index) + "_weight", w);
    archive.write("features_" + std::to_string(index) + "_bias", torch::zeros({out}));
    weights.push_back(w);
    index += 2;                                         // conv, ReLU
    if (k == 1 || k == 3 || k == 6 || k == 9) ++index;  // and the max-pool closing a stage
  }
  archive.save_to(path.string());
  return weights;
}

TEST(PaperConfiguration, TrainsTwoStepsOnCpuFromVgg16Weights) {
  const ScratchDir dir;
  // The fixture's layout with a two-frame training split.
  const fs::path root = dir / "layout";
  fs::create_directories(root);
  const fs::path data = testing::pipelineData().root / "data";
  for (const char* name : {"raw_data", "satmap", "satellite"}) {
    fs::create_symlink(data / name, root / name);
  }
  std::vector<SplitEntry> train = readSplitFile(data / "train_files.txt");
  train.resize(2);
  writeSplitFile(root / "train_files.txt", train);

  PidlocConfig config = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_paper.yaml");
  config.data.root = root.string();
  // The fixture's camera is half KITTI's size: at the paper's 1242 x 375 the encoder would only
  // see the same pixels upsampled, at four times the cost.
  config.data.ground_width = 621;
  config.data.ground_height = 188;
  config.network.pretrained = (dir / "vgg16.pt").string();
  config.train.device = "cpu";
  config.train.batch_size = 1;
  config.train.epochs = 1;
  config.train.threads = 2;
  config.train.out = (dir / "run").string();
  const std::vector<torch::Tensor> vgg = writeVggWeights(config.network.pretrained);

  const TrainSummary summary = trainPidloc(config, false);
  EXPECT_EQ(summary.steps, 2);
  EXPECT_TRUE(std::isfinite(summary.last_loss));
  ASSERT_TRUE(fs::exists(dir / "run" / "model.pt"));

  // The encoder started from the file and moved a little: two Adam steps at 1e-4.
  net::PidlocNet trained(config);
  net::loadCheckpoint(dir / "run" / "model.pt", config, trained, nullptr, torch::kCPU);
  ASSERT_EQ(trained->unet->encoder_convs.size(), vgg.size());
  double most = 0.0;
  for (std::size_t k = 0; k < vgg.size(); ++k) {
    const double moved =
        (trained->unet->encoder_convs[k]->weight - vgg[k]).abs().max().item<double>();
    EXPECT_LT(moved, 1e-3) << "conv " << k;  // a fresh start would be 0.1 away
    most = std::max(most, moved);
  }
  EXPECT_GT(most, 0.0);  // and the training reached it
}

}  // namespace
}  // namespace pidloc
