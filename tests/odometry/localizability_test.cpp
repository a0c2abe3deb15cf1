// The odometry's covariance sees what the surfaces constrain: a straight corridor (flat road,
// two smooth walls) leaves the along-track motion free, and a wall across the road pins it.
// The scans are ray-cast as a spinning 64-beam LiDAR samples them, rings on the ground and all,
// which is what made point-to-point ICP believe it had measured the along-track motion.
#include "pidloc/frontend/odometry/localizability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "pidloc/frontend/odometry/lidar_odometry.h"

namespace pidloc::odometry {
namespace {

// The points where the rays of a 64 x 900 sweep from `sensor` (level, facing +x) meet the ground
// 1.7 m below it, two walls at y = +-6 m and, when given, a wall across the road at x = `cross`;
// each sweep starts at its own azimuth phase, and ranges have 2 cm of noise.
std::vector<Eigen::Vector3d> sweep(const Eigen::Vector3d& sensor, std::optional<double> cross,
                                   unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  const double phase = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  std::vector<Eigen::Vector3d> points;
  for (int ring = 0; ring < 64; ++ring) {
    const double elevation = (-24.8 + 26.8 * ring / 63.0) * M_PI / 180.0;
    for (int column = 0; column < 900; ++column) {
      const double azimuth = 2.0 * M_PI * (column + phase) / 900.0;
      const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth),
                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      double range = 80.0;
      if (d.z() < 0.0) range = std::min(range, 1.7 / -d.z());
      if (d.y() > 0.0) range = std::min(range, (6.0 - sensor.y()) / d.y());
      if (d.y() < 0.0) range = std::min(range, (-6.0 - sensor.y()) / d.y());
      if (cross && d.x() > 0.0) range = std::min(range, (*cross - sensor.x()) / d.x());
      if (range < 80.0) points.push_back((range + noise(rng)) * d);
    }
  }
  return points;
}

// The odometry's second frame, 1 m further along the road, after a first frame seeded with
// that velocity (as an INS gives it at the start) or with none.
OdometryFrame secondFrame(std::optional<double> cross, bool seeded = true) {
  LidarOdometryConfig config;
  config.deskew = false;
  LidarOdometry odometry(config);
  if (seeded) odometry.setInitialMotion(toPose3({1.0, 0.0, 0.0}), 0.1);
  odometry.registerFrame(sweep(Eigen::Vector3d::Zero(), cross, 1), {}, 0.0);
  return odometry.registerFrame(sweep(Eigen::Vector3d(1.0, 0.0, 0.0), cross, 2), {}, 0.1);
}

double sigma(const OdometryFrame& frame, int axis) {
  return std::sqrt(frame.covariance(axis, axis));
}

void print(const char* what, const OdometryFrame& f) {
  std::printf("%s: motion x %.3f m, sigma x %.3f y %.3f z %.3f m, condition %.2e\n", what,
              f.motion.translation().x(), sigma(f, 0), sigma(f, 1), sigma(f, 2), f.condition);
}

// Point-to-point ICP alone stops near 0 m here (its residuals are smallest where this sweep's
// rings lie on the last one's): the motion along the corridor is the prediction's, with the
// prediction's sigma, while the walls and the road hold the rest.
TEST(Localizability, AlongACorridorTheMotionIsThePredictions) {
  const OdometryFrame corridor = secondFrame(std::nullopt);
  print("corridor", corridor);
  ASSERT_FALSE(corridor.failed()) << corridor.reason;
  // Nearer the prediction's 1 m than ICP's 0 m: the scan still has a little information along
  // the corridor (the sweep's noise, the walls' far ends), and one Gauss-Newton step.
  EXPECT_GT(corridor.motion.translation().x(), 0.8);
  EXPECT_LT(corridor.motion.translation().x(), 1.05);
  const double predicted_sigma = LidarOdometryConfig{}.prediction_sigma_translation;
  EXPECT_GT(sigma(corridor, 0), 0.9 * predicted_sigma);
  EXPECT_LT(sigma(corridor, 0), 1.5 * predicted_sigma);
  EXPECT_LT(sigma(corridor, 1), 0.05);
  EXPECT_LT(sigma(corridor, 2), 0.05);
  EXPECT_TRUE(corridor.degenerate());

  // A wall across the road gives the scan the along-track information it lacked.
  const OdometryFrame closed = secondFrame(12.0);
  print("with a wall across", closed);
  ASSERT_FALSE(closed.failed()) << closed.reason;
  EXPECT_NEAR(closed.motion.translation().x(), 1.0, 0.05);
  EXPECT_FALSE(closed.degenerate());
  EXPECT_GT(closed.condition, 10.0 * corridor.condition);
}

TEST(Localizability, WithoutAVelocityNothingHoldsTheAlongTrackMotion) {
  const OdometryFrame corridor = secondFrame(std::nullopt, false);
  print("corridor, no velocity", corridor);
  ASSERT_FALSE(corridor.failed()) << corridor.reason;
  EXPECT_GT(sigma(corridor, 0), 10.0 * sigma(corridor, 1));  // ICP's own: 2 cm each
  EXPECT_LT(sigma(corridor, 1), 0.05);
  EXPECT_LT(sigma(corridor, 2), 0.05);
}

TEST(Localizability, PlaneInformationHasNoAlongTrackPartInACorridor) {
  VoxelHashMap map(1.0, 100.0, 20);
  map.update(sweep(Eigen::Vector3d::Zero(), std::nullopt, 1), Pose3::Identity());
  const std::vector<Eigen::Vector3d> scan = sweep(Eigen::Vector3d::Zero(), std::nullopt, 2);
  const PlaneInformation planes = planeInformation(scan, map, Pose3::Identity(), 1.5, 1.0);
  ASSERT_GT(planes.planes, 1000u);
  // Ground normals are z, wall normals y: x gets (numerically) nothing.
  EXPECT_LT(planes.information(0, 0), 1e-3 * planes.information(1, 1));
  EXPECT_GT(planes.information(2, 2), 100.0);
  EXPECT_LT(planes.residual_variance, 1e-3);  // the ranges' 2 cm noise, twice
}

}  // namespace
}  // namespace pidloc::odometry
