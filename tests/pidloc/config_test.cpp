// The PIDLoc configurations: validation, the shipped files, fingerprints.
#include <gtest/gtest.h>

#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/io/data_error.h"

namespace pidloc {
namespace {

TEST(PidlocConfig, ShippedConfigurationsParse) {
  const PidlocConfig cpu = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  EXPECT_EQ(cpu.train.device, "cpu");
  EXPECT_EQ(cpu.network.branches, "PID");
  const PidlocConfig paper = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_paper.yaml");
  // The paper's setting: 512x512 tiles at 0.2 m/px, 5000 points, VGG-16, batch 4, 30 epochs,
  // Adam 1e-4, +-20 m / +-10 deg, 3 levels x 5 iterations.
  EXPECT_EQ(paper.data.satellite_size, 512);
  EXPECT_NEAR(paper.data.tile_metres_per_pixel, 0.2, 0.01);
  EXPECT_EQ(paper.data.num_points, 5000);
  EXPECT_EQ(paper.network.encoder, "vgg16");
  EXPECT_EQ(paper.network.encoder_widths, (std::vector<int>{64, 128, 256, 512, 512}));
  EXPECT_EQ(paper.train.batch_size, 4);
  EXPECT_EQ(paper.train.epochs, 30);
  EXPECT_DOUBLE_EQ(paper.train.learning_rate, 1e-4);
  EXPECT_DOUBLE_EQ(paper.data.shift_x_m, 20.0);
  EXPECT_DOUBLE_EQ(paper.data.shift_yaw_deg, 10.0);
  EXPECT_EQ(paper.network.iterations, 5);
  EXPECT_NE(cpu.fingerprint(), paper.fingerprint());
}

TEST(PidlocConfig, UnknownKeysAndBadValuesAreErrors) {
  EXPECT_THROW(parsePidlocConfig("network:\n  brnaches: PID\n", "<t>"), DataError);
  EXPECT_THROW(parsePidlocConfig("network:\n  branches: PIX\n", "<t>"), DataError);
  EXPECT_THROW(parsePidlocConfig("data:\n  num_points: 8\n  min_points: 9\n", "<t>"), DataError);
  EXPECT_THROW(parsePidlocConfig("train:\n  device: tpu\n", "<t>"), DataError);
  EXPECT_THROW(parsePidlocConfig("network:\n  encoder_depth: 4\n  encoder_widths: [1, 2]\n", "<t>"),
               DataError);
  EXPECT_NO_THROW(parsePidlocConfig("", "<t>"));
}

TEST(PidlocConfig, FingerprintFollowsTheArchitectureOnly) {
  const PidlocConfig a = parsePidlocConfig("train:\n  epochs: 3\n", "<a>");
  const PidlocConfig b = parsePidlocConfig("train:\n  epochs: 7\n  learning_rate: 0.01\n", "<b>");
  const PidlocConfig c = parsePidlocConfig("network:\n  pose_head: maxpool\n", "<c>");
  const PidlocConfig d = parsePidlocConfig("data:\n  num_points: 256\n", "<d>");
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
  EXPECT_NE(a.fingerprint(), c.fingerprint());
  EXPECT_NE(a.fingerprint(), d.fingerprint());
}

}  // namespace
}  // namespace pidloc
