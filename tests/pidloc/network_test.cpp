// The PIDLoc network: sampling and projection conventions, the D branch's analytic gradient,
// output shapes for every ablation, one training step, checkpoints.
#include "pidloc/frontend/pidloc/internal/network.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pidloc/frontend/pidloc/internal/checkpoint.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/training/internal/losses.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/satellite_tile.h"
#include "tests/pidloc/tiny.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace F = torch::nn::functional;
using testing::ScratchDir;
using testing::tinyConfig;
using testing::tinyFrame;

net::FrameBatch tinyBatch(const PidlocConfig& c) {
  return net::collate({tinyFrame(c, 11), tinyFrame(c, 21, Pose2{-3.0, 4.0, 0.1})});
}

TEST(PidlocSampling, BilinearSampleEqualsGridSample) {
  torch::manual_seed(0);
  const torch::Tensor map = torch::randn({2, 3, 7, 9});
  // Inside, on the border and outside the map (zero padding).
  const torch::Tensor u = torch::rand({2, 50}) * 12 - 1.5, v = torch::rand({2, 50}) * 10 - 1.5;
  const net::BilinearSample s = net::bilinearSample(map, u, v, false);
  const torch::Tensor grid =
      torch::stack({(u + 0.5) * 2 / 9 - 1, (v + 0.5) * 2 / 7 - 1}, -1).unsqueeze(1);
  const torch::Tensor ref =
      F::grid_sample(map, grid,
                     F::GridSampleFuncOptions().align_corners(false).padding_mode(torch::kZeros))
          .squeeze(2);
  EXPECT_LT((s.value - ref).abs().max().item<double>(), 1e-5);
}

TEST(PidlocProjection, KnownPointProjectsToKnownPixelInBothViews) {
  // Satellite: vehicle-frame point (10, 2) seen from pose (3, -4, 30 deg), 512 px at 0.2 m/px:
  // E = 3 + 10 cos30 - 2 sin30 = 10.660, N = -4 + 10 sin30 + 2 cos30 = 2.732,
  // u = 256 + E / 0.2 = 309.30, v = 256 - N / 0.2 = 242.34.
  const torch::Tensor pts = torch::tensor({10.0, 2.0, 0.5}, torch::kDouble).view({1, 1, 3});
  const torch::Tensor pose = torch::tensor({3.0, -4.0, M_PI / 6}, torch::kDouble).view({1, 1, 3});
  const torch::Tensor tile = torch::tensor({512.0, 0.2}, torch::kDouble).view({1, 2});
  const net::SatelliteProjection p = net::projectToSatellite(pts, pose, tile, false);
  const double east = 3 + 10 * std::cos(M_PI / 6) - 2 * std::sin(M_PI / 6);
  const double north = -4 + 10 * std::sin(M_PI / 6) + 2 * std::cos(M_PI / 6);
  EXPECT_NEAR(p.u.item<double>(), 256 + east / 0.2, 1e-9);
  EXPECT_NEAR(p.v.item<double>(), 256 - north / 0.2, 1e-9);
  EXPECT_NEAR(p.u.item<double>(), 309.3013, 1e-3);
  EXPECT_NEAR(p.v.item<double>(), 242.3397, 1e-3);
  // The same pixel as io's SatelliteTile geometry.
  SatelliteTile t;
  t.image = cv::Mat(512, 512, CV_8UC3);
  t.metres_per_pixel = 0.2;
  const Eigen::Vector2d px = t.pixelOf({east, north});
  EXPECT_NEAR(p.u.item<double>(), px.x(), 1e-9);
  EXPECT_NEAR(p.v.item<double>(), px.y(), 1e-9);

  // Ground: camera point (1, 0.5, 10) with f = 700, c = (600, 180) -> (670, 215).
  const torch::Tensor pc = torch::tensor({1.0, 0.5, 10.0}, torch::kDouble).view({1, 1, 3});
  const torch::Tensor K =
      torch::tensor({700.0, 0.0, 600.0, 0.0, 700.0, 180.0, 0.0, 0.0, 1.0}, torch::kDouble)
          .view({1, 3, 3});
  const auto [ug, vg] = net::projectToGround(pc, K);
  EXPECT_NEAR(ug.item<double>(), 670.0, 1e-9);
  EXPECT_NEAR(vg.item<double>(), 215.0, 1e-9);

  // A map at half resolution sampled at that pixel: a map whose value is its own column index
  // returns the pixel's coordinate in that map, (u + 0.5) / 2 - 0.5.
  const torch::Tensor cols =
      torch::arange(256, torch::kDouble).view({1, 1, 1, 256}).expand({1, 1, 256, 256}).contiguous();
  const torch::Tensor ul =
      net::toLevelPixels(p.u.view({1, 1}), torch::tensor(512.0, torch::kDouble), 256);
  const torch::Tensor vl =
      net::toLevelPixels(p.v.view({1, 1}), torch::tensor(512.0, torch::kDouble), 256);
  EXPECT_NEAR(net::bilinearSample(cols, ul, vl, false).value.item<double>(),
              (p.u.item<double>() + 0.5) / 2 - 0.5, 1e-9);
}

TEST(PidlocDBranch, AnalyticGradientEqualsAutograd) {
  for (const std::string level_name : {"0", "2"}) {
    const int level = std::stoi(level_name);
    const PidlocConfig c = tinyConfig("PID");
    net::PidlocNet model(c);
    model->to(torch::kDouble);
    net::FrameBatch b = tinyBatch(c);
    for (torch::Tensor* t : {&b.ground, &b.satellite, &b.points_camera, &b.points_vehicle, &b.K,
                             &b.image_size, &b.tile, &b.initial, &b.ground_truth})
      *t = t->to(torch::kDouble);
    const torch::Tensor fs = model->unet->forward(b.satellite)[std::size_t(level)].detach();
    const torch::Tensor fg = torch::randn({2, fs.size(1), 16}, torch::kDouble);
    const torch::Tensor pose = b.initial.clone().requires_grad_(true);
    torch::Tensor e, de;
    model->pointFeatures(level, pose, fg, fs, b, &e, &de);
    ASSERT_EQ(de.sizes(), (std::vector<int64_t>{2, fs.size(1), 16, 3}));
    double worst = 0, largest = 0;
    for (int64_t bi = 0; bi < 2; ++bi)
      for (int64_t ci = 0; ci < e.size(1); ++ci)
        for (int64_t n = 0; n < e.size(2); ++n) {
          const torch::Tensor g = torch::autograd::grad({e[bi][ci][n]}, {pose}, {}, true)[0];
          worst = std::max(worst, (g[bi] - de[bi][ci][n]).abs().max().item<double>());
          largest = std::max(largest, g.abs().max().item<double>());
        }
    EXPECT_LT(worst, 1e-4) << "level " << level;
    EXPECT_GT(largest, 1e-3) << "the test must see non-zero gradients";
  }
}

TEST(PidlocNetwork, OutputShapesForEveryBranchAndHead) {
  struct Case {
    std::string branches, head;
    bool pe;
  };
  std::vector<Case> cases;
  for (const char* br : {"P", "PI", "PD", "PID"})
    for (const char* head : {"spe", "avgpool", "maxpool", "weighted"})
      cases.push_back({br, head, true});
  cases.push_back({"PID", "spe", false});
  cases.push_back({"P", "avgpool", false});
  for (const Case& k : cases) {
    const PidlocConfig c = tinyConfig(k.branches, k.head, k.pe);
    net::PidlocNet model(c);
    const net::FrameBatch b = tinyBatch(c);
    torch::NoGradGuard g;
    const net::PidlocOutput out = model->forward(b);
    ASSERT_EQ(out.levels.size(), 3u) << k.branches << " " << k.head;
    EXPECT_EQ(out.iterations.size(), 3u * 2u);
    for (const torch::Tensor& p : out.levels) {
      EXPECT_EQ(p.sizes(), (std::vector<int64_t>{2, 3}));
      EXPECT_TRUE(torch::isfinite(p).all().item<bool>());
    }
    const auto fs = model->unet->forward(b.satellite);
    for (int l = 0; l < 3; ++l) {
      const torch::Tensor fg = torch::zeros({2, c.network.feature_dims[std::size_t(l)], 16});
      const torch::Tensor f = model->pointFeatures(l, b.initial, fg, fs[std::size_t(l)], b);
      EXPECT_EQ(f.size(1), model->inputChannels(l)) << k.branches << " " << k.head;
      EXPECT_EQ(f.size(2), 16);
    }
  }
  // Channel bookkeeping of the I and D branches: 4 features, axes layout with yaw, 2 per side
  // -> 12 candidates; PE adds 8.
  net::PidlocNet pid(tinyConfig("PID"));
  EXPECT_EQ(pid->candidateOffsets(0).size(0), 12);
  EXPECT_EQ(pid->inputChannels(0), 4 + 4 * 12 + 4 + 8);
  PidlocConfig grid_config = tinyConfig("PI");
  grid_config.network.i_layout = "grid";
  EXPECT_EQ(net::PidlocNet(grid_config)->candidateOffsets(0).size(0), 24 + 4);
  EXPECT_EQ(net::PidlocNet(tinyConfig("P", "spe", false))->inputChannels(1), 4);
}

TEST(PidlocNetwork, UnetLevelsAreCoarseToFine) {
  const PidlocConfig c = tinyConfig();
  net::PidlocNet model(c);
  const auto maps = model->unet->forward(torch::randn({1, 3, 32, 32}));
  ASSERT_EQ(maps.size(), 3u);
  EXPECT_EQ(maps[0].size(3), 8);
  EXPECT_EQ(maps[1].size(3), 16);
  EXPECT_EQ(maps[2].size(3), 32);
  // Unit-length features.
  EXPECT_NEAR(maps[2].norm(2, 1).mean().item<double>(), 1.0, 1e-4);
}

TEST(PidlocTraining, OneStepOnATinyBatchLowersTheLoss) {
  const PidlocConfig c = tinyConfig();
  torch::manual_seed(5);
  net::PidlocNet model(c);
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-3));
  const net::FrameBatch b = tinyBatch(c);
  const torch::Tensor before = net::pidlocLoss(model->forward(b), b.ground_truth, 1.0);
  adam.zero_grad();
  before.backward();
  torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
  adam.step();
  const torch::Tensor after = net::pidlocLoss(model->forward(b), b.ground_truth, 1.0);
  EXPECT_LT(after.item<double>(), before.item<double>());
  // The gains are learnable and received gradients.
  EXPECT_TRUE(model->k_p.grad().defined());
  EXPECT_TRUE(model->k_d.grad().defined());
}

PidlocConfig withCovarianceHead(const PidlocConfig& c) {
  std::string yaml = c.source_text;
  yaml.replace(yaml.find("network:\n"), 9, "network:\n  covariance_head: diagonal\n");
  return parsePidlocConfig(yaml, "<tiny with covariance head>");
}

TEST(PidlocCovarianceHead, NllTrainsTheHeadWithoutMovingTheEstimate) {
  const PidlocConfig c = withCovarianceHead(tinyConfig());
  EXPECT_NE(c.fingerprint(), tinyConfig().fingerprint());
  torch::manual_seed(5);
  net::PidlocNet model(c);
  ASSERT_TRUE(model->covariance_head);
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-2));
  const net::FrameBatch b = tinyBatch(c);
  const net::PidlocOutput out = model->forward(b);
  ASSERT_EQ(out.log_sigma.sizes(), (std::vector<int64_t>{2, 3}));
  const torch::Tensor before = net::covarianceNll(out, b.ground_truth, model->range);
  adam.zero_grad();
  before.backward();
  // Only the head learns from its NLL: the features and the pose regressor get no gradient.
  for (const auto& p : model->named_parameters()) {
    const bool head = p.key().rfind("covariance_head", 0) == 0;
    const bool has_grad =
        p.value().grad().defined() && p.value().grad().abs().sum().item<double>() > 0;
    EXPECT_EQ(has_grad, head) << p.key();
  }
  adam.step();
  const net::PidlocOutput after = model->forward(b);
  EXPECT_LT(net::covarianceNll(after, b.ground_truth, model->range).item<double>(),
            before.item<double>());
  EXPECT_TRUE(torch::equal(after.levels.back(), out.levels.back()));
}

TEST(PidlocCovarianceHead, MapCovarianceTurnsWithTheEstimateAndScales) {
  net::PidlocOutput out;
  out.levels.push_back(torch::tensor({{0.0f, 0.0f, float(M_PI / 2)}}));
  // sigma = range * exp(o): longitudinal 2 m, lateral 1 m, yaw 0.1 rad with range (4, 4, 0.2).
  out.log_sigma = torch::log(torch::tensor({{0.5f, 0.25f, 0.5f}}));
  const torch::Tensor range = torch::tensor({4.0f, 4.0f, 0.2f});
  const torch::Tensor cov = net::mapCovariance(out, range, torch::tensor({2.0f}));
  // Heading north: longitudinal is y, lateral is x.
  EXPECT_NEAR(cov[0][0][0].item<double>(), 2.0 * 1.0, 1e-5);
  EXPECT_NEAR(cov[0][1][1].item<double>(), 2.0 * 4.0, 1e-5);
  EXPECT_NEAR(cov[0][2][2].item<double>(), 2.0 * 0.01, 1e-6);
  EXPECT_NEAR(cov[0][0][1].item<double>(), 0.0, 1e-5);
}

TEST(PidlocCovarianceHead, LocalizerReportsTheScaledCovarianceAndKeepsTheScale) {
  const PidlocConfig c = withCovarianceHead(tinyConfig());
  PidlocLocalizer a(c);
  ASSERT_TRUE(a.hasCovariance());
  EXPECT_DOUBLE_EQ(a.covarianceScale(), 1.0);
  const PidlocFrame f = tinyFrame(c, 31);
  const Eigen::Matrix3d c1 = *a.localize(f).covariance;
  EXPECT_GT(c1.determinant(), 0.0);
  a.setCovarianceScale(3.0);
  const Eigen::Matrix3d c3 = *a.localize(f).covariance;
  EXPECT_LT((c3 - 3.0 * c1).norm(), 1e-5 * c3.norm());
  const ScratchDir dir;
  const std::filesystem::path path = dir / "cov.pt";
  a.save(path);
  const PidlocLocalizer b = PidlocLocalizer::load(path);
  EXPECT_DOUBLE_EQ(b.covarianceScale(), 3.0);
  EXPECT_FALSE(PidlocLocalizer(tinyConfig()).localize(f).covariance.has_value());
}

TEST(PidlocCheckpoint, RoundTripGivesTheSameOutput) {
  const PidlocConfig c = tinyConfig();
  const ScratchDir dir;
  const std::filesystem::path path = dir / "roundtrip.pt";
  const PidlocLocalizer a(c);
  a.save(path);
  const PidlocLocalizer b = PidlocLocalizer::load(path);
  const PidlocFrame f = tinyFrame(c, 31);
  const PidlocResult ra = a.localize(f), rb = b.localize(f);
  EXPECT_DOUBLE_EQ(ra.pose.x, rb.pose.x);
  EXPECT_DOUBLE_EQ(ra.pose.yaw, rb.pose.yaw);
  EXPECT_EQ(readCheckpointInfo(path).fingerprint, c.fingerprint());
}

TEST(PidlocCheckpoint, CheckpointFromAnotherConfigurationIsAClearError) {
  const ScratchDir dir;
  const std::filesystem::path path = dir / "other.pt";
  PidlocLocalizer(tinyConfig("PID")).save(path);
  try {
    PidlocLocalizer::load(path, tinyConfig("P"));
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("fingerprint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another network"), std::string::npos) << e.what();
  }
  // Training settings are not part of the fingerprint: a changed epoch count still resumes.
  EXPECT_EQ(tinyConfig("PID", "spe", true, "  epochs: 99\n").fingerprint(),
            tinyConfig("PID").fingerprint());
  // Not a checkpoint at all.
  std::filesystem::path junk = dir / "junk.pt";
  { std::ofstream(junk) << "not a checkpoint"; }
  EXPECT_THROW(PidlocLocalizer::load(junk), DataError);
  EXPECT_THROW(PidlocLocalizer::load(path.string() + ".missing"), DataError);
}

// train.init_from: a P-only network starts from a tracker's checkpoint (PID with a covariance
// head, another fingerprint): every tensor both have, by name and shape, is the tracker's; the
// rest keep their seeded values.
TEST(PidlocCheckpoint, InitFromCopiesTheWeightsAnotherConfigurationShares) {
  const ScratchDir dir;
  const std::filesystem::path path = dir / "tracker.pt";
  const PidlocConfig tracker = withCovarianceHead(tinyConfig("PID"));
  torch::manual_seed(11);
  PidlocLocalizer(tracker).save(path);
  net::PidlocNet source(tracker);
  net::loadCheckpoint(path, tracker, source, nullptr, torch::kCPU);
  const auto source_tensors = source->named_parameters();

  const PidlocConfig p_only = tinyConfig("P");
  ASSERT_NE(p_only.fingerprint(), tracker.fingerprint());
  torch::manual_seed(12);
  net::PidlocNet target(p_only);
  const auto seeded = target->named_parameters();
  std::vector<torch::Tensor> before;
  for (const auto& p : seeded) before.push_back(p.value().clone());
  const std::size_t copied = net::copyMatchingWeights(path, target, torch::kCPU);

  std::size_t shared = 0, kept = 0, encoder = 0;
  for (std::size_t i = 0; i < seeded.size(); ++i) {
    const std::string& name = seeded[i].key();
    const torch::Tensor& now = seeded[i].value();
    const torch::Tensor* from = source_tensors.find(name);
    if (from != nullptr && from->sizes() == now.sizes()) {
      EXPECT_TRUE(torch::equal(now, *from)) << name;
      ++shared;
      encoder += name.rfind("unet", 0) == 0;
    } else {
      EXPECT_TRUE(torch::equal(now, before[i])) << name;
      ++kept;
    }
  }
  EXPECT_GT(encoder, 0u);  // the features carry over
  EXPECT_GT(kept, 0u);     // P-only's pose regressor sees other inputs: not copied
  EXPECT_EQ(copied, shared);
  // The shift range is this configuration's, not the tracker's (+-5 m there, +-20 m here).
  EXPECT_FLOAT_EQ(target->range[0].item<float>(), float(p_only.data.shift_x_m));

  // A missing or foreign file is an error naming it, and the network is left as it was.
  std::filesystem::path junk = dir / "junk.pt";
  { std::ofstream(junk) << "not a checkpoint"; }
  for (const std::filesystem::path& bad : {junk, dir / "missing.pt"}) {
    try {
      net::copyMatchingWeights(bad, target, torch::kCPU);
      FAIL() << "expected a DataError for " << bad;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  }
}

TEST(PidlocNetwork, Vgg16WeightsLoadFromAnArchive) {
  PidlocConfig c = tinyConfig();
  c.network.encoder = "vgg16";
  c.network.encoder_widths = {64, 128, 256, 512, 512};
  c.network.encoder_convs = {2, 2, 3, 3, 3};
  net::UNet unet(c.network);
  torch::serialize::OutputArchive archive;
  const std::vector<int> index{0, 2, 5, 7, 10, 12, 14, 17, 19, 21, 24, 26, 28};
  for (std::size_t k = 0; k < index.size(); ++k) {
    archive.write("features_" + std::to_string(index[k]) + "_weight",
                  torch::full_like(unet->encoder_convs[k]->weight, 0.25));
    archive.write("features_" + std::to_string(index[k]) + "_bias",
                  torch::full_like(unet->encoder_convs[k]->bias, -1.0));
  }
  const ScratchDir dir;
  const std::filesystem::path path = dir / "vgg.pt";
  archive.save_to(path.string());
  unet->loadVgg16(path.string());
  EXPECT_DOUBLE_EQ(unet->encoder_convs[12]->weight.mean().item<double>(), 0.25);
  EXPECT_DOUBLE_EQ(unet->encoder_convs[3]->bias.mean().item<double>(), -1.0);
  torch::serialize::OutputArchive partial;
  partial.write("features_0_weight", torch::zeros({64, 3, 3, 3}));
  partial.save_to(path.string());
  EXPECT_THROW(unet->loadVgg16(path.string()), DataError);
}

}  // namespace
}  // namespace pidloc
