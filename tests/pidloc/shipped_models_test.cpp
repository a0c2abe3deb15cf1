// The checkpoints in models/: each loads with the current code, was made with the
// configuration file its README names (same fingerprint), localizes a KITTI-size frame to a
// finite pose, and refines the starts of a simulated drive that no model trained on. A change to
// a configuration's network keys, or to the network's parameters, that would strand a shipped
// model fails here rather than in a user's run.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "pidloc/frontend/pidloc/localization_metrics.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/training/frame_loader.h"
#include "tests/pidloc/tiny.h"
#include "tests/pipeline/pipeline_test_support.h"

namespace pidloc {
namespace {

struct ShippedModel {
  std::string file, config, branches;
  bool covariance;
};
// For ctest's test names: the file, not the struct's bytes.
void PrintTo(const ShippedModel& m, std::ostream* os) {
  *os << m.file;
}

class ShippedModels : public ::testing::TestWithParam<ShippedModel> {};

TEST_P(ShippedModels, LoadsIntoItsConfigurationAndLocalizes) {
  const ShippedModel& m = GetParam();
  PidlocConfig expected = loadPidlocConfig(std::string(PIDLOC_SOURCE_DIR "/configs/") + m.config);
  expected.network.branches = m.branches;
  const PidlocLocalizer localizer =
      PidlocLocalizer::load(std::string(PIDLOC_SOURCE_DIR "/models/") + m.file, expected);
  EXPECT_EQ(localizer.hasCovariance(), m.covariance);
  // How the points are drawn is outside the fingerprint; the model was trained with one draw,
  // and the configuration file that names it must say which.
  EXPECT_EQ(
      storedPidlocConfig(std::string(PIDLOC_SOURCE_DIR "/models/") + m.file).data.point_sampling,
      expected.data.point_sampling)
      << m.file;

  // A camera image and tile of the KITTI sizes; points 3-20 m ahead.
  const PidlocConfig& c = localizer.config();
  PidlocFrame f = makeFrame(c.data, testing::randomImage(1242, 375, 1),
                            testing::randomImage(c.data.tile_size, c.data.tile_size, 2),
                            testing::viewPoints(2000, 3), testing::tinyK() * 20.0,
                            testing::cameraToVehicle(), c.data.tile_metres_per_pixel, "<frame>", 4);
  f.initial = {0.3 * c.data.shift_x_m, -0.2 * c.data.shift_y_m, 0.1};
  const PidlocResult r = localizer.localize(f);
  ASSERT_TRUE(std::isfinite(r.pose.x) && std::isfinite(r.pose.y) && std::isfinite(r.pose.yaw));
  EXPECT_EQ(r.covariance.has_value(), m.covariance);
}

// A shipped model on the pipeline fixture's drive (seed 3: a world no shipped model trained on),
// from starts spread over the model's range with tiles cut around them.
Refinement refinementOnTheFixtureDrive(const std::string& file) {
  const PidlocLocalizer localizer =
      PidlocLocalizer::load(std::string(PIDLOC_SOURCE_DIR "/models/") + file);
  const PidlocDataConfig& data = localizer.config().data;
  const CrossViewFrames frames(testing::pipelineData().root / "data", "train", data);
  std::vector<FrameError> errors;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // Starts on a spiral: every direction, 30-70 % of the range, yaw +-half its range.
    const double angle = 2.39996 * double(i), radius = 0.3 + 0.4 * double(i % 5) / 4.0;
    const Pose2 offset{radius * data.shift_x_m * std::cos(angle),
                       radius * data.shift_y_m * std::sin(angle),
                       (i % 2 ? 0.5 : -0.5) * data.shift_yaw_deg * M_PI / 180.0};
    const PidlocFrame f = frames.load(i, offset);
    errors.push_back(
        frameError(localizer.localize(f).pose, f.ground_truth, 0.0, std::nullopt, f.initial));
  }
  EXPECT_GE(errors.size(), 20u);
  return summarize(errors).refinement.value();
}

// The models a user runs (the PID single-frame model, the loop's wide model, the tracker) must end
// closer to the truth than they started: median error at most 0.8x the median start error, most
// frames improved. An untrained or broken model, or one that echoes its start, fails.
TEST(ShippedModelsOnAnUnseenDrive, PidAndTrackerRefineTheStartsOfAnUnseenDrive) {
  for (const char* file : {"pidloc_cpu_pid.pt", "pidloc_cpu_wide.pt", "pidloc_cpu_track.pt",
                           "pidloc_cpu_track_yaw.pt"}) {
    const Refinement r = refinementOnTheFixtureDrive(file);
    EXPECT_LE(r.final_median_m, 0.8 * r.start_median_m) << file << refinementJson(r);
    EXPECT_GE(r.improved_fraction, 0.6) << file << refinementJson(r);
  }
}

// The ablation the P-only model is shipped for: on the same frames the full PID model is the
// better one, in where it ends (median), in yaw and in how little it echoes its start (slope).
// Not in the fraction improved: on 32 frames that moves by single frames (the two models
// improve about as many, while PID's median and yaw error are well below P-only's).
TEST(ShippedModelsOnAnUnseenDrive, PidBeatsPOnlyOnTheSameFrames) {
  const Refinement pid = refinementOnTheFixtureDrive("pidloc_cpu_pid.pt");
  const Refinement p = refinementOnTheFixtureDrive("pidloc_cpu_p.pt");
  EXPECT_LT(pid.final_median_m, p.final_median_m) << refinementJson(pid) << refinementJson(p);
  EXPECT_LT(pid.final_yaw_median_deg, p.final_yaw_median_deg);
  EXPECT_LT(pid.slope, p.slope);
}

INSTANTIATE_TEST_SUITE_P(
    Models, ShippedModels,
    ::testing::Values(ShippedModel{"pidloc_cpu_pid.pt", "pidloc_cpu.yaml", "PID", false},
                      ShippedModel{"pidloc_cpu_p.pt", "pidloc_cpu.yaml", "P", false},
                      ShippedModel{"pidloc_cpu_wide.pt", "pidloc_cpu.yaml", "PID", false},
                      ShippedModel{"pidloc_cpu_track.pt", "pidloc_track.yaml", "PID", true},
                      ShippedModel{"pidloc_cpu_track_yaw.pt", "pidloc_track.yaml", "PID", true}),
    [](const ::testing::TestParamInfo<ShippedModel>& info) {
      std::string name = info.param.file.substr(0, info.param.file.find('.'));
      for (char& ch : name)
        if (ch == '_') ch = 'X';
      return name;
    });

}  // namespace
}  // namespace pidloc
