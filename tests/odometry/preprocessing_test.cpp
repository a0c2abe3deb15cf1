#include "pidloc/frontend/odometry/preprocessing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pidloc/frontend/odometry/deskew.h"
#include "pidloc/geometry/lie.h"

namespace pidloc::odometry {
namespace {

TEST(CropRange, KeepsTheRingAndDropsNonFinitePointsWithTheirTimestamps) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> points = {{1, 0, 0},  {10, 0, 0},  {nan, 0, 0},
                                         {0, 50, 0}, {200, 0, 0}, {0, 0, -30}};
  std::vector<double> times = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  EXPECT_EQ(cropRange(&points, &times, 5.0, 100.0), 1u);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0], Eigen::Vector3d(10, 0, 0));
  EXPECT_EQ(points[2], Eigen::Vector3d(0, 0, -30));
  EXPECT_EQ(times, (std::vector<double>{0.1, 0.3, 0.5}));
}

TEST(VoxelDownsample, KeepsTheFirstPointOfEachVoxel) {
  // Either side of zero: floor, not truncation, so -0.1 and 0.1 are different voxels.
  const std::vector<Eigen::Vector3d> points = {
      {0.1, 0.1, 0.1}, {0.9, 0.9, 0.9}, {-0.1, 0.1, 0.1}, {1.2, 0.0, 0.0}, {0.5, 0.5, 0.5}};
  const std::vector<Eigen::Vector3d> kept = voxelDownsample(points, 1.0);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[0], points[0]);
  EXPECT_EQ(kept[1], points[2]);
  EXPECT_EQ(kept[2], points[3]);
}

TEST(VoxelDownsample, ManyPointsOneVoxelEach) {
  std::vector<Eigen::Vector3d> grid;
  for (int x = -20; x < 20; ++x)
    for (int y = -20; y < 20; ++y)
      for (int k = 0; k < 3; ++k) grid.emplace_back(x + 0.5 + 0.1 * k, y + 0.5, 0.5);
  EXPECT_EQ(voxelDownsample(grid, 1.0).size(), 1600u);
}

TEST(AzimuthTimestamps, SweepStartsBehindAndFacesForwardHalfway) {
  const std::vector<double> t =
      azimuthTimestamps({{-10, 1e-9, 0}, {0, 10, 0}, {10, 0, 0}, {0, -10, 0}});
  EXPECT_NEAR(t[0], 0.0, 1e-6);
  EXPECT_NEAR(t[1], 0.25, 1e-12);  // clockwise seen from above: left comes before front
  EXPECT_NEAR(t[2], 0.5, 1e-12);
  EXPECT_NEAR(t[3], 0.75, 1e-12);
}

TEST(Deskew, MovesPointsToMidSweep) {
  Vector6d xi;
  xi << 1.0, 0.0, 0.0, 0.0, 0.0, 0.1;
  const Pose3 sweep = expSE3(xi);
  std::vector<Eigen::Vector3d> points = {{10, 0, 0}, {-10, 0, 0}, {3, 4, 5}};
  const std::vector<Eigen::Vector3d> original = points;
  deskew(&points, {0.5, 1.0, 0.0}, sweep);
  EXPECT_LT((points[0] - original[0]).norm(), 1e-12);
  EXPECT_LT((points[1] - expSE3(0.5 * xi) * original[1]).norm(), 1e-9);
  EXPECT_LT((points[2] - expSE3(-0.5 * xi) * original[2]).norm(), 1e-9);
}

}  // namespace
}  // namespace pidloc::odometry
