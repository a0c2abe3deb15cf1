#include "pidloc/eval/kitti_odometry_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "synthetic_trajectories.h"

namespace pidloc::eval {
namespace {
using testing::makePose;
using testing::rotationAbout;
using testing::straightLine;

// On a straight line of 1 m steps the devkit's segment of length L from frame f ends at frame
// f + L + 1 (the first whose distance exceeds L), so it spans L + 1 metres. Returns the mean over
// all segments the devkit forms of value(L).
template <typename PerLength>
double devkitMeanOverSegments(std::size_t frames, PerLength value) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t first = 0; first < frames; first += 10) {
    for (double length : kittiSegmentLengths()) {
      if (first + static_cast<std::size_t>(length) + 1 >= frames) continue;
      sum += value(length);
      ++count;
    }
  }
  return sum / count;
}

TEST(KittiOdometryMetrics, ConstantScaleErrorOfOnePercentOnAStraightLine) {
  const std::size_t frames = 1000;  // 999 m: every length up to 800 m has segments
  const std::vector<Pose3> gt = straightLine(frames, 1.0);
  const std::vector<Pose3> est = straightLine(frames, 1.01);

  const KittiOdometryErrors errors = kittiOdometryErrors(gt, est);
  ASSERT_TRUE(errors.translation_error_pct.has_value());
  // Each segment: 0.01 (L + 1) m of error over L m.
  const double expected =
      100.0 * devkitMeanOverSegments(frames, [](double L) { return 0.01 * (L + 1.0) / L; });
  EXPECT_NEAR(*errors.translation_error_pct, expected, 1e-9);
  EXPECT_NEAR(*errors.translation_error_pct, 1.0, 0.01);  // 1 % up to the devkit's "+1 frame"
  EXPECT_NEAR(*errors.rotation_error_deg_per_100m, 0.0, 1e-9);

  // Segment bookkeeping as in the devkit: (f, L) pairs with a last frame inside the sequence.
  std::size_t expected_segments = 0;
  for (std::size_t f = 0; f < frames; f += 10) {
    for (double L : kittiSegmentLengths()) expected_segments += f + L + 1 < frames ? 1 : 0;
  }
  EXPECT_EQ(errors.segments.size(), expected_segments);
  EXPECT_EQ(errors.segments.front().first_frame, 0u);
  EXPECT_DOUBLE_EQ(errors.segments.front().length_m, 100.0);
  // 100 m over 102 frames at the devkit's 10 Hz.
  EXPECT_NEAR(errors.segments.front().speed_m_per_s, 100.0 / 10.2, 1e-9);
}

TEST(KittiOdometryMetrics, ConstantHeadingDriftGivesAKnownRotationError) {
  // Positions exact, heading drifting by w rad a frame: a segment of L + 1 frames is off by
  // w (L + 1) rad.
  const std::size_t frames = 900;
  const double w = 1e-4;
  const std::vector<Pose3> gt = straightLine(frames, 1.0);
  std::vector<Pose3> est;
  for (std::size_t i = 0; i < frames; ++i) {
    est.push_back(makePose(rotationAbout(Eigen::Vector3d::UnitY(), w * i), gt[i].translation()));
  }
  const KittiOdometryErrors errors = kittiOdometryErrors(gt, est);
  ASSERT_TRUE(errors.rotation_error_deg_per_100m.has_value());
  const double expected_rad_per_m =
      devkitMeanOverSegments(frames, [&](double L) { return w * (L + 1.0) / L; });
  EXPECT_NEAR(*errors.rotation_error_deg_per_100m, 100.0 * expected_rad_per_m * 180.0 / M_PI, 1e-9);
}

TEST(KittiOdometryMetrics, PerfectEstimateHasZeroErrors) {
  const std::vector<Pose3> gt = straightLine(300, 1.0);
  const KittiOdometryErrors errors = kittiOdometryErrors(gt, gt);
  EXPECT_NEAR(*errors.translation_error_pct, 0.0, 1e-12);
  EXPECT_NEAR(*errors.rotation_error_deg_per_100m, 0.0, 1e-12);
}

TEST(KittiOdometryMetrics, TooShortForAnySegmentReportsNothing) {
  const std::vector<Pose3> gt = straightLine(101, 1.0);  // exactly 100 m: none exceeds 100
  const KittiOdometryErrors errors = kittiOdometryErrors(gt, gt);
  EXPECT_TRUE(errors.segments.empty());
  EXPECT_FALSE(errors.translation_error_pct.has_value());
  EXPECT_FALSE(errors.rotation_error_deg_per_100m.has_value());

  // One frame more, and the single segment (0, 100 m) exists.
  EXPECT_EQ(kittiOdometryErrors(straightLine(102, 1.0), straightLine(102, 1.0)).segments.size(),
            1u);
}

TEST(KittiOdometryMetrics, LastFrameFromSegmentLengthIsStrict) {
  const std::vector<double> distances = {0.0, 50.0, 100.0, 150.0};
  EXPECT_EQ(lastFrameFromSegmentLength(distances, 0, 100.0), 3u);  // 100 is not > 100
  EXPECT_EQ(lastFrameFromSegmentLength(distances, 1, 50.0), 3u);
  EXPECT_FALSE(lastFrameFromSegmentLength(distances, 2, 100.0).has_value());
}

TEST(KittiOdometryMetrics, RejectsDifferentLengths) {
  EXPECT_THROW(kittiOdometryErrors(straightLine(10, 1.0), straightLine(11, 1.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace pidloc::eval
