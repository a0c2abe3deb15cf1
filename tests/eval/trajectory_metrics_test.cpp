#include "pidloc/eval/trajectory_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "pidloc/eval/error_statistics.h"
#include "synthetic_trajectories.h"

namespace pidloc::eval {
namespace {
using testing::makePose;
using testing::rotationAbout;
using testing::straightLine;

TEST(ErrorStatistics, MatchesNumpyDefinitions) {
  const ErrorStatistics odd = summarizeErrors({3.0, 1.0, 2.0});
  EXPECT_EQ(odd.count, 3u);
  EXPECT_DOUBLE_EQ(odd.mean, 2.0);
  EXPECT_DOUBLE_EQ(odd.median, 2.0);
  EXPECT_DOUBLE_EQ(odd.max, 3.0);
  EXPECT_DOUBLE_EQ(odd.rmse, std::sqrt(14.0 / 3.0));

  const ErrorStatistics even = summarizeErrors({4.0, 1.0, 3.0, 10.0});
  EXPECT_DOUBLE_EQ(even.median, 3.5);  // mean of the two middle values
  EXPECT_THROW(summarizeErrors({}), std::invalid_argument);
}

// gt moves 1 m a frame along x; est moves 1.1, 1.3, 1.1, 1.3, ... m, so that its per-frame
// translation errors alternate 0.1 and 0.3 m.
std::vector<Pose3> alternatingSteps(std::size_t count) {
  std::vector<Pose3> poses;
  double x = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    if (i > 0) x += i % 2 == 1 ? 1.1 : 1.3;
    poses.push_back(makePose(Eigen::Matrix3d::Identity(), {x, 0.0, 0.0}));
  }
  return poses;
}

TEST(RelativePoseError, KnownTranslationErrors) {
  std::vector<Pose3> gt;
  for (int i = 0; i < 9; ++i) gt.push_back(makePose(Eigen::Matrix3d::Identity(), {1.0 * i, 0, 0}));
  const std::vector<Pose3> est = alternatingSteps(9);

  const RelativePoseError delta1 = relativePoseError(gt, est, {1, false});
  ASSERT_EQ(delta1.translation_errors_m.size(), 8u);
  EXPECT_NEAR(delta1.translation_m.mean, 0.2, 1e-12);
  EXPECT_NEAR(delta1.translation_m.rmse, std::sqrt(0.05), 1e-12);  // sqrt((0.01 + 0.09) / 2)
  EXPECT_NEAR(delta1.rotation_deg.rmse, 0.0, 1e-12);

  // delta 2, evo's non-overlapping pairs (0,2), (2,4), (4,6), (6,8): each 0.4 m too long.
  const RelativePoseError delta2 = relativePoseError(gt, est, {2, false});
  ASSERT_EQ(delta2.translation_errors_m.size(), 4u);
  EXPECT_NEAR(delta2.translation_m.rmse, 0.4, 1e-12);
  EXPECT_NEAR(delta2.translation_m.max, 0.4, 1e-12);

  // delta 3, all pairs (i, i+3), i = 0..5: errors 0.1+0.3+0.1 or 0.3+0.1+0.3 alternately.
  const RelativePoseError delta3 = relativePoseError(gt, est, {3, true});
  ASSERT_EQ(delta3.translation_errors_m.size(), 6u);
  EXPECT_NEAR(delta3.translation_m.mean, 0.6, 1e-12);
  EXPECT_NEAR(delta3.translation_m.rmse, std::sqrt((0.25 + 0.49) / 2), 1e-12);
}

TEST(RelativePoseError, KnownRotationErrorInDegrees) {
  // est turns 2 degrees more than gt about its up axis every frame, in place.
  const double extra = 2.0 * M_PI / 180.0;
  std::vector<Pose3> gt, est;
  for (int i = 0; i < 11; ++i) {
    const Eigen::Matrix3d r = rotationAbout(Eigen::Vector3d::UnitZ(), 0.1 * i);
    gt.push_back(makePose(r, {0, 0, 0}));
    est.push_back(makePose(r * rotationAbout(Eigen::Vector3d::UnitZ(), extra * i), {0, 0, 0}));
  }
  const RelativePoseError rpe = relativePoseError(gt, est, {1, false});
  EXPECT_NEAR(rpe.rotation_deg.rmse, 2.0, 1e-9);
  EXPECT_NEAR(rpe.rotation_deg.mean, 2.0, 1e-9);
  EXPECT_NEAR(rpe.translation_m.rmse, 0.0, 1e-12);
  EXPECT_NEAR(relativePoseError(gt, est, {5, false}).rotation_deg.mean, 10.0, 1e-9);
}

TEST(RelativePoseError, IsBlindToARigidTransformOfTheEstimate) {
  const std::vector<Pose3> gt = straightLine(20, 1.5);
  std::vector<Pose3> est;
  const Pose3 t = makePose(rotationAbout({1, 1, 0}, 0.8), {10, -3, 2});
  for (const Pose3& p : gt) est.push_back(t * p);
  const RelativePoseError rpe = relativePoseError(gt, est, {3, true});
  EXPECT_NEAR(rpe.translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(rpe.rotation_deg.max, 0.0, 1e-6);
}

TEST(RelativePoseError, TooShortForTheDeltaIsEmptyNotZero) {
  const std::vector<Pose3> gt = straightLine(3, 1.0);
  EXPECT_TRUE(relativePoseError(gt, gt, {3, false}).empty());
  EXPECT_FALSE(relativePoseError(gt, gt, {2, false}).empty());
  EXPECT_THROW(relativePoseError(gt, gt, {0, false}), std::invalid_argument);
}

TEST(TrajectoryMetrics, DifferentLengthsNameBothCounts) {
  const std::vector<Pose3> gt = straightLine(5, 1.0);
  const std::vector<Pose3> est = straightLine(4, 1.0);
  try {
    absolutePoseError(gt, est, Alignment::kNone);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(relativePoseError(gt, est), std::invalid_argument);
  EXPECT_THROW(absolutePoseError({}, {}, Alignment::kNone), std::invalid_argument);
}

TEST(TrajectoryMetrics, TravelledDistancesAccumulate) {
  const std::vector<double> d = travelledDistances(straightLine(4, 2.5));
  ASSERT_EQ(d.size(), 4u);
  EXPECT_DOUBLE_EQ(d[0], 0.0);
  EXPECT_DOUBLE_EQ(d[3], 7.5);
}

TEST(TrajectoryMetrics, RotationAngleIsSafeAtTheLimits) {
  EXPECT_DOUBLE_EQ(rotationAngle(Eigen::Matrix3d::Identity()), 0.0);
  EXPECT_NEAR(rotationAngle(rotationAbout({0, 1, 0}, M_PI)), M_PI, 1e-9);
  // A trace a rounding above 3 must not give NaN.
  EXPECT_DOUBLE_EQ(rotationAngle(Eigen::Matrix3d::Identity() * (1.0 + 1e-15)), 0.0);
}

}  // namespace
}  // namespace pidloc::eval
