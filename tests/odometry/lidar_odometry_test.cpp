// The whole pipeline on the six real KITTI scans and on bad input.
#include "pidloc/frontend/odometry/lidar_odometry.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "pidloc/frontend/odometry/odometry_config.h"
#include "pidloc/io/config_reader.h"
#include "pidloc/io/data_error.h"
#include "tests/odometry/test_support.h"

namespace pidloc::odometry {
namespace {
using testing::knownMotion;
using testing::realScans;
using testing::rotationErrorDeg;
using testing::toDouble;
using testing::transformed;

void expectSymmetricPositiveDefinite(const Matrix6d& covariance) {
  EXPECT_LT((covariance - covariance.transpose()).norm(), 1e-12 * covariance.norm());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(covariance);
  EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
}

TEST(LidarOdometry, RealScansGivePlausibleMotion) {
  LidarOdometry odometry;
  std::vector<OdometryFrame> frames;
  for (std::size_t i = 0; i < realScans().size(); ++i) {
    frames.push_back(odometry.registerFrame(realScans()[i], 0.1 * i));
    const OdometryFrame& f = frames.back();
    std::printf(
        "frame %zu flags %u points %zu/%zu/%zu corr %zu planes %zu it %d sigma %.3f cond %.4g "
        "rms %.3f t %.3f %.3f %.3f rot %.3f deg sd_t %.4f sd_r %.4f deg\n",
        f.index, f.flags, f.input_points, f.cropped_points, f.source_points, f.correspondences,
        f.planes, f.iterations, f.sigma, f.condition, f.residual_rms, f.motion.translation().x(),
        f.motion.translation().y(), f.motion.translation().z(),
        logSO3(f.motion.linear()).norm() * 180 / M_PI, std::sqrt(f.covariance(0, 0)),
        std::sqrt(f.covariance(5, 5)) * 180 / M_PI);
  }
  EXPECT_EQ(frames[0].flags, static_cast<unsigned>(kOdometryInitial));
  EXPECT_TRUE(frames[0].pose.isApprox(Pose3::Identity()));
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const OdometryFrame& f = frames[i];
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(f.flags, 0u) << f.reason;
    const double distance = f.motion.translation().norm();
    EXPECT_LT(distance, 3.5);  // 126 km/h at 10 Hz
    if (i >= 2) {
      // The speed changes by under 1 m/s in 0.1 s (1 g): the steps' lengths differ by < 0.1 m.
      EXPECT_LT(std::abs(distance - frames[i - 1].motion.translation().norm()), 0.1);
    }
    EXPECT_LT(logSO3(f.motion.linear()).norm() * 180.0 / M_PI, 10.0);
    expectSymmetricPositiveDefinite(f.covariance);
    EXPECT_TRUE(f.pose.isApprox(frames[i - 1].pose * f.motion, 1e-9));
    if (i >= 2 && distance > 0.2) {
      // A car does not reverse between scans 0.1 s apart: consecutive steps point the same way.
      const Eigen::Vector3d previous = frames[i - 1].motion.translation().normalized();
      EXPECT_GT(previous.dot(f.motion.translation().normalized()), 0.9);
    }
  }
}

TEST(LidarOdometry, RecoversAKnownMotionOfARealScan) {
  LidarOdometryConfig config;
  config.deskew = false;  // the copy is rigidly moved, not re-swept
  LidarOdometry odometry(config);
  const std::vector<Eigen::Vector3d> scan = toDouble(realScans()[0]);
  const Pose3 motion = knownMotion();
  odometry.registerFrame(scan);
  // The sensor moved by `motion`: the same world point now has coordinates motion^-1 * p.
  const OdometryFrame frame = odometry.registerFrame(transformed(scan, motion.inverse()));
  EXPECT_EQ(frame.flags, 0u) << frame.reason;
  EXPECT_LT((frame.motion.translation() - motion.translation()).norm(), 0.02);
  EXPECT_LT(rotationErrorDeg(frame.motion, motion), 0.1);
}

TEST(LidarOdometry, TheHeadingFloorIsItsOwn) {
  // The same two real scans with two heading floors: the registered frame's covariance differs
  // by the floors' variances in the heading (about the LiDAR's z), and nowhere else.
  const auto secondFrame = [](double floor_yaw_deg) {
    LidarOdometryConfig config;
    config.floor_sigma_rotation_deg = 0.05;
    config.floor_sigma_yaw_deg = floor_yaw_deg;
    LidarOdometry odometry(config);
    odometry.registerFrame(realScans()[0], 0.0);
    return odometry.registerFrame(realScans()[1], 0.1);
  };
  const OdometryFrame low = secondFrame(0.01), high = secondFrame(0.2);
  ASSERT_EQ(low.flags, 0u) << low.reason;
  ASSERT_TRUE(low.motion.isApprox(high.motion, 1e-12));
  Matrix6d expected = Matrix6d::Zero();
  expected(5, 5) = std::pow(0.2 * M_PI / 180.0, 2) - std::pow(0.01 * M_PI / 180.0, 2);
  EXPECT_LT((high.covariance - low.covariance - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LidarOdometry, AThreePointScanIsAFailedFrameNotACrash) {
  LidarOdometry odometry;
  odometry.registerFrame(realScans()[0], 0.0);
  const OdometryFrame good = odometry.registerFrame(realScans()[1], 0.1);
  ASSERT_EQ(good.flags, 0u) << good.reason;
  std::vector<Eigen::Vector3d> three = {{10, 0, 0}, {0, 10, 0}, {10, 10, 1}};
  const OdometryFrame bad = odometry.registerFrame(three, {}, 0.2);
  EXPECT_TRUE(bad.failed());
  EXPECT_FALSE(bad.reason.empty());
  // Constant velocity: the same motion again, with a large covariance.
  EXPECT_TRUE(bad.motion.isApprox(good.motion, 1e-9));
  EXPECT_GT(bad.covariance(0, 0), 25.0 * good.covariance(0, 0));
  expectSymmetricPositiveDefinite(bad.covariance);
  // The map survived: the next real scan registers.
  const OdometryFrame next = odometry.registerFrame(realScans()[3], 0.3);
  EXPECT_FALSE(next.failed()) << next.reason;
}

TEST(LidarOdometry, EmptyAndNonFiniteScansAreFlagged) {
  LidarOdometry odometry;
  const OdometryFrame empty = odometry.registerFrame(PointCloud{});
  EXPECT_TRUE(empty.failed());
  EXPECT_TRUE(empty.pose.isApprox(Pose3::Identity()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> bad(500, Eigen::Vector3d(nan, 1.0, 2.0));
  const OdometryFrame non_finite = odometry.registerFrame(bad);
  EXPECT_TRUE(non_finite.failed());
  EXPECT_EQ(non_finite.cropped_points, 0u);
  EXPECT_TRUE(non_finite.pose.matrix().allFinite());
  // The first usable scan then starts the map.
  const OdometryFrame first = odometry.registerFrame(realScans()[0]);
  EXPECT_EQ(first.flags, static_cast<unsigned>(kOdometryInitial));
}

TEST(LidarOdometry, ICPThatDoesNotConvergeFallsBackToThePrediction) {
  LidarOdometryConfig config;
  config.registration.max_iterations = 1;
  config.deskew = false;
  LidarOdometry odometry(config);
  const std::vector<Eigen::Vector3d> scan = toDouble(realScans()[0]);
  odometry.registerFrame(scan);
  const OdometryFrame frame = odometry.registerFrame(transformed(scan, knownMotion().inverse()));
  EXPECT_TRUE(frame.failed());
  EXPECT_NE(frame.reason.find("converge"), std::string::npos) << frame.reason;
  EXPECT_TRUE(frame.motion.isApprox(Pose3::Identity()));  // no velocity yet: standing still
}

TEST(LidarOdometry, RepeatedFailuresRestartTheMap) {
  LidarOdometryConfig config;
  config.max_consecutive_failures = 2;
  LidarOdometry odometry(config);
  odometry.registerFrame(realScans()[0]);
  EXPECT_FALSE(odometry.localMap().empty());
  odometry.registerFrame(PointCloud{});
  odometry.registerFrame(PointCloud{});
  EXPECT_TRUE(odometry.localMap().empty());
  const OdometryFrame restart = odometry.registerFrame(realScans()[3]);
  // The restarted frame's motion is only the constant-velocity guess: flagged, and uncertain.
  EXPECT_EQ(restart.flags, static_cast<unsigned>(kOdometryInitial | kOdometryFailed));
  EXPECT_GT(restart.covariance(0, 0), 0.5);
}

TEST(LidarOdometry, FewPointsClusteredFarAwayAreDegenerate) {
  // A lone pole 30 m ahead, nothing else: a yaw about the sensor and a sideways step move it
  // the same way, and rotation about the pole's own axis is not observed at all.
  LidarOdometryConfig config;
  config.min_range = 0.0;
  config.min_points = 10;
  config.min_correspondences = 10;
  config.voxel_size = 0.2;
  config.deskew = false;
  std::vector<Eigen::Vector3d> pole;
  for (int i = 0; i < 400; ++i) {
    const double angle = 0.3 * i;
    pole.emplace_back(30.0 + 0.3 * std::cos(angle), 0.3 * std::sin(angle), -1.5 + 0.01 * i);
  }
  LidarOdometry odometry(config);
  odometry.registerFrame(pole);
  const OdometryFrame frame = odometry.registerFrame(pole);
  std::printf("pole: flags %u cond %.3g reason %s\n", frame.flags, frame.condition,
              frame.reason.c_str());
  EXPECT_TRUE(frame.degenerate() || frame.failed());
}

TEST(LidarOdometry, RejectsInconsistentConfiguration) {
  LidarOdometryConfig config;
  config.min_range = 200.0;
  EXPECT_THROW(LidarOdometry{config}, std::invalid_argument);
  config = {};
  config.voxel_size = 0.0;
  EXPECT_THROW(LidarOdometry{config}, std::invalid_argument);
}

TEST(OdometryConfig, TheShippedFileHoldsTheDefaultsAndEveryKey) {
  ConfigFile file =
      ConfigFile::load(std::filesystem::path(PIDLOC_SOURCE_DIR) / "configs" / "odometry.yaml");
  const LidarOdometryConfig read = readOdometryConfig(file.root().section("odometry"));
  EXPECT_NO_THROW(file.finish());
  const LidarOdometryConfig defaults;
  EXPECT_EQ(read.max_range, defaults.max_range);
  EXPECT_EQ(read.min_range, defaults.min_range);
  EXPECT_EQ(read.voxel_size, defaults.voxel_size);
  EXPECT_EQ(read.max_points_per_voxel, defaults.max_points_per_voxel);
  EXPECT_EQ(read.deskew, defaults.deskew);
  EXPECT_EQ(read.registration.max_iterations, defaults.registration.max_iterations);
  EXPECT_EQ(read.degenerate_ratio, defaults.degenerate_ratio);
  EXPECT_EQ(read.floor_sigma_translation, defaults.floor_sigma_translation);
  EXPECT_EQ(read.floor_sigma_rotation_deg, defaults.floor_sigma_rotation_deg);
  EXPECT_EQ(read.floor_sigma_yaw_deg, defaults.floor_sigma_yaw_deg);
  EXPECT_EQ(read.failed_sigma_rotation_deg, defaults.failed_sigma_rotation_deg);
}

TEST(OdometryConfig, UnknownKeysAndBadValuesAreErrors) {
  ConfigFile typo = ConfigFile::parse("odometry:\n  voxel_sise: 0.5\n", "typo.yaml");
  readOdometryConfig(typo.root().section("odometry"));
  EXPECT_THROW(typo.finish(), DataError);
  ConfigFile range = ConfigFile::parse("odometry:\n  voxel_size: -1\n", "range.yaml");
  EXPECT_THROW(readOdometryConfig(range.root().section("odometry")), DataError);
  ConfigFile crossed =
      ConfigFile::parse("odometry:\n  min_range: 50\n  max_range: 40\n", "crossed.yaml");
  EXPECT_THROW(readOdometryConfig(crossed.root().section("odometry")), DataError);
}

}  // namespace
}  // namespace pidloc::odometry
