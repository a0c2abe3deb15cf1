#include "pidloc/io/point_cloud.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;
using testing::sharedData;

TEST(VelodyneScan, ReadsTheSixRealScans) {
  for (int i = 0; i < 6; ++i) {
    const auto path = sharedData() / "kitti_velodyne_scans" / fmt::format("{:06d}.bin", i);
    const PointCloud cloud = readVelodyneScan(path);
    EXPECT_EQ(cloud.size(), std::filesystem::file_size(path) / 16) << path;
    EXPECT_GT(cloud.size(), 100000u);
    std::size_t within_80m = 0;
    for (std::size_t k = 0; k < cloud.size(); ++k) {
      ASSERT_GE(cloud.reflectance[k], 0.0f);
      ASSERT_LE(cloud.reflectance[k], 1.0f);
      const float range = cloud.points[k].norm();
      ASSERT_LT(range, 130.0f) << "HDL-64E range";
      within_80m += range < 80.0f;
    }
    EXPECT_GT(within_80m, cloud.size() * 9 / 10);
  }
}

TEST(VelodyneScan, SizeNotMultipleOf16IsAnError) {
  const std::vector<char> bytes(16 * 3 + 5, 0);
  expectDataError([&] { parseVelodyneScan(bytes.data(), bytes.size(), "scan.bin"); },
                  {"scan.bin", "byte 48", "multiple of 16", "53 bytes"});
}

TEST(VelodyneScan, NanOrInfIsAnErrorNamingTheOffset) {
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::vector<float> values = {1, 2, 3, 0.5f, 4, 5, bad, 0.1f};
    expectDataError(
        [&] {
          parseVelodyneScan(reinterpret_cast<const char*>(values.data()), values.size() * 4,
                            "s.bin");
        },
        {"s.bin", "byte 24", "point 1", "finite"});
  }
}

TEST(VelodyneScan, WriteThenReadIsExact) {
  ScratchDir dir;
  const PointCloud real = readVelodyneScan(sharedData() / "kitti_velodyne_scans" / "000003.bin");
  writeVelodyneScan(dir / "copy.bin", real);
  const PointCloud back = readVelodyneScan(dir / "copy.bin");
  ASSERT_EQ(back.size(), real.size());
  for (std::size_t k = 0; k < real.size(); k += 101) {
    EXPECT_EQ(back.points[k], real.points[k]);
    EXPECT_EQ(back.reflectance[k], real.reflectance[k]);
  }
}

TEST(VelodyneScan, EmptyFileIsAnEmptyCloudAndMissingFileAnError) {
  ScratchDir dir;
  testing::writeText(dir / "empty.bin", "");
  EXPECT_TRUE(readVelodyneScan(dir / "empty.bin").empty());
  expectDataError([&] { readVelodyneScan(dir / "none.bin"); }, {"none.bin", "cannot open"});
}

}  // namespace
}  // namespace pidloc
