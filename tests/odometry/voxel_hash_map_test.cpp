#include "pidloc/frontend/odometry/voxel_hash_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

namespace pidloc::odometry {
namespace {

TEST(VoxelIndex, FindsWhatWasInsertedThroughRehashes) {
  VoxelIndex index;
  for (int i = 0; i < 5000; ++i) {
    EXPECT_EQ(index.findOrInsert(Voxel(i % 17 - 8, i / 17 - 100, -i), i), i);
  }
  EXPECT_EQ(index.size(), 5000u);
  for (int i = 0; i < 5000; ++i) EXPECT_EQ(index.find(Voxel(i % 17 - 8, i / 17 - 100, -i)), i);
  EXPECT_EQ(index.find(Voxel(1000, 1000, 1000)), VoxelIndex::kAbsent);
  EXPECT_EQ(index.findOrInsert(Voxel(-8, -100, 0), 77), 0);  // present: value kept
}

TEST(VoxelHashMap, CapsAndSpreadsPointsPerVoxel) {
  VoxelHashMap map(1.0, 100.0, 5);
  std::vector<Eigen::Vector3d> points;
  std::mt19937 random(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) points.emplace_back(unit(random), unit(random), unit(random));
  map.addPoints(points);
  EXPECT_EQ(map.numVoxels(), 1u);
  EXPECT_EQ(map.numPoints(), 5u);
  const std::vector<Eigen::Vector3d> kept = map.pointCloud();
  for (std::size_t a = 0; a < kept.size(); ++a)
    for (std::size_t b = a + 1; b < kept.size(); ++b)
      EXPECT_GE((kept[a] - kept[b]).norm(), 1.0 / std::sqrt(5.0));
}

TEST(VoxelHashMap, NearestLooksIntoNeighbouringVoxels) {
  VoxelHashMap map(1.0, 100.0, 20);
  map.addPoints({{0.05, 0.5, 0.5}, {-0.9, 0.5, 0.5}, {3.5, 3.5, 3.5}});
  Eigen::Vector3d closest;
  double distance2 = 0;
  ASSERT_TRUE(map.nearest({-0.1, 0.5, 0.5}, &closest, &distance2));
  EXPECT_EQ(closest, Eigen::Vector3d(0.05, 0.5, 0.5));
  EXPECT_NEAR(distance2, 0.15 * 0.15, 1e-12);
  EXPECT_FALSE(map.nearest({10, 10, 10}, &closest, &distance2));
  EXPECT_FALSE(VoxelHashMap(1.0, 10.0, 3).nearest({0, 0, 0}, &closest, &distance2));
}

TEST(VoxelHashMap, PrunedSearchFindsTheTrueNearestWithinAVoxel) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) points.emplace_back(u(random), u(random), 0.2 * u(random));
  VoxelHashMap map(1.0, 100.0, 20);
  map.addPoints(points);
  const std::vector<Eigen::Vector3d> stored = map.pointCloud();
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d q(u(random), u(random), u(random));
    double brute = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : stored) brute = std::min(brute, (p - q).squaredNorm());
    Eigen::Vector3d closest;
    double distance2 = 0;
    const bool found = map.nearest(q, &closest, &distance2);
    if (brute < 1.0) {  // then it lies in the 27 voxels around q
      ASSERT_TRUE(found);
      EXPECT_DOUBLE_EQ(distance2, brute);
      ++checked;
    }
    EXPECT_FALSE(map.nearest(q, &closest, &distance2, 0.5 * brute) && distance2 >= 0.5 * brute);
  }
  EXPECT_GT(checked, 500);
}

// pointsNear() against a brute-force search over the whole map.
TEST(VoxelHashMap, PointsNearFindsEveryPointWithinTheRadius) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-4.0, 4.0);
  std::vector<Eigen::Vector3d> points(3000);
  for (auto& p : points) p = Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
  VoxelHashMap map(1.0, 100.0, 20);
  map.addPoints(points);
  const std::vector<Eigen::Vector3d> kept = map.pointCloud();
  for (const double radius : {0.3, 0.7, 1.0, 1.5, 2.2}) {
    for (int q = 0; q < 20; ++q) {
      const Eigen::Vector3d query(coordinate(rng), coordinate(rng), coordinate(rng));
      std::vector<Eigen::Vector3d> found;
      map.pointsNear(query, radius, &found);
      const auto within = std::count_if(kept.begin(), kept.end(), [&](const Eigen::Vector3d& p) {
        return (p - query).norm() <= radius;
      });
      EXPECT_EQ(static_cast<long>(found.size()), within) << "radius " << radius;
      for (const Eigen::Vector3d& p : found) EXPECT_LE((p - query).norm(), radius);
    }
  }
}

TEST(VoxelHashMap, UpdateTransformsAndForgetsFarVoxels) {
  VoxelHashMap map(1.0, 10.0, 20);
  map.addPoints({{0.5, 0.5, 0.5}, {50.5, 0.5, 0.5}});
  Pose3 pose = Pose3::Identity();
  pose.translation() = Eigen::Vector3d(45, 0, 0);
  map.update({{1.0, 2.0, 0.0}}, pose);
  // Seen from x = 45 with a 10 m radius only the voxel at 50 and the new point remain.
  EXPECT_EQ(map.numVoxels(), 2u);
  Eigen::Vector3d closest;
  double distance2 = 0;
  ASSERT_TRUE(map.nearest({46.1, 2.0, 0.0}, &closest, &distance2));
  EXPECT_EQ(closest, Eigen::Vector3d(46, 2, 0));
  ASSERT_TRUE(map.nearest({50.5, 0.6, 0.5}, &closest, &distance2));
  EXPECT_FALSE(map.nearest({0.5, 0.5, 0.5}, &closest, &distance2));
}

}  // namespace
}  // namespace pidloc::odometry
