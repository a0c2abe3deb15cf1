// The checkpoints in models/: each loads with the code of this commit, was made with the
// configuration file its README names (same fingerprint), and localizes a KITTI-size frame to a
// finite pose inside the search range. A change to a configuration's network keys, or to the
// network's parameters, that would strand a shipped model fails here rather than in a user's run.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "frontend/pidloc/frame_loader.h"
#include "frontend/pidloc/localizer.h"
#include "tests/pidloc/tiny.h"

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

  // A camera image and tile of the KITTI sizes; points 3-20 m ahead.
  const PidlocConfig& c = localizer.config();
  PidlocFrame f = makeFrame(c.data, testing::randomImage(1242, 375, 1),
                            testing::randomImage(c.data.tile_size, c.data.tile_size, 2),
                            testing::viewPoints(2000, 3), testing::tinyK() * 20.0,
                            testing::cameraToVehicle(), c.data.tile_metres_per_pixel, "<frame>", 4);
  f.initial = {0.3 * c.data.shift_x_m, -0.2 * c.data.shift_y_m, 0.1};
  const PidlocResult r = localizer.localize(f);
  ASSERT_TRUE(std::isfinite(r.pose.x) && std::isfinite(r.pose.y) && std::isfinite(r.pose.yaw));
  // Each level moves at most its range per iteration (network.level_scale x shift range).
  double reach = 0.0;
  for (double s : c.network.level_scale) reach += s * c.network.iterations;
  EXPECT_LE(std::abs(r.pose.x - f.initial.x), reach * c.data.shift_x_m + 1e-6);
  EXPECT_LE(std::abs(r.pose.y - f.initial.y), reach * c.data.shift_y_m + 1e-6);
  EXPECT_EQ(r.covariance.has_value(), m.covariance);
}

INSTANTIATE_TEST_SUITE_P(
    Models, ShippedModels,
    ::testing::Values(ShippedModel{"pidloc_cpu_pid.pt", "pidloc_cpu.yaml", "PID", false},
                      ShippedModel{"pidloc_cpu_p.pt", "pidloc_cpu.yaml", "P", false},
                      ShippedModel{"pidloc_cpu_track.pt", "pidloc_track.yaml", "PID", true}),
    [](const ::testing::TestParamInfo<ShippedModel>& info) {
      std::string name = info.param.file.substr(0, info.param.file.find('.'));
      for (char& ch : name)
        if (ch == '_') ch = 'X';
      return name;
    });

}  // namespace
}  // namespace pidloc
