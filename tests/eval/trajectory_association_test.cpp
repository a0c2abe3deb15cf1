#include "pidloc/eval/trajectory_association.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "synthetic_trajectories.h"

namespace pidloc::eval {
namespace {
using testing::straightLine;

Trajectory stamped(const std::vector<double>& stamps) {
  Trajectory t;
  t.stamps = stamps;
  t.poses = straightLine(stamps.size(), 1.0);
  for (std::size_t i = 0; i < stamps.size(); ++i) t.poses[i].translation().x() = stamps[i];
  return t;
}

TEST(TrajectoryAssociation, PairsNearestStampsWithinTheTolerance) {
  // gt at 10 Hz; est at 20 Hz, 4 ms late, starting later and ending earlier.
  std::vector<double> gt_stamps, est_stamps;
  for (int i = 0; i < 20; ++i) gt_stamps.push_back(0.1 * i);
  for (int i = 0; i < 25; ++i) est_stamps.push_back(0.504 + 0.05 * i);
  const AssociatedPoses pairs = associateTrajectories(stamped(gt_stamps), stamped(est_stamps));

  EXPECT_TRUE(pairs.by_timestamp);
  // gt 0.5 ... 1.7 s have an est stamp 4 ms away (the shorter gt is the reference).
  ASSERT_EQ(pairs.ground_truth.size(), 13u);
  for (std::size_t k = 0; k < pairs.ground_truth.size(); ++k) {
    EXPECT_NEAR(pairs.stamps[k], 0.5 + 0.1 * k, 1e-12);
    EXPECT_NEAR(pairs.ground_truth[k].translation().x(), pairs.stamps[k], 1e-12);
    EXPECT_NEAR(pairs.estimate[k].translation().x() - pairs.ground_truth[k].translation().x(),
                0.004, 1e-9);
  }
}

TEST(TrajectoryAssociation, ShorterEstimateIsTheReference) {
  const AssociatedPoses pairs =
      associateTrajectories(stamped({0.0, 0.1, 0.2, 0.3, 0.4}), stamped({0.105, 0.298}));
  ASSERT_EQ(pairs.estimate.size(), 2u);
  EXPECT_NEAR(pairs.stamps[0], 0.1, 1e-12);
  EXPECT_NEAR(pairs.stamps[1], 0.3, 1e-12);
}

TEST(TrajectoryAssociation, NoStampWithinToleranceIsAnError) {
  EXPECT_THROW(associateTrajectories(stamped({0.0, 0.1}), stamped({5.0, 5.1})),
               std::invalid_argument);
  // A larger tolerance accepts the same pair.
  EXPECT_EQ(associateTrajectories(stamped({0.0, 0.1}), stamped({0.05, 0.15}), 0.06).stamps.size(),
            2u);
}

TEST(TrajectoryAssociation, WithoutStampsPairsByIndexAndNeedsEqualLengths) {
  Trajectory gt, est;
  gt.poses = straightLine(4, 1.0);
  est.poses = straightLine(3, 1.0);
  try {
    associateTrajectories(gt, est);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("has 4 poses"), std::string::npos) << message;
    EXPECT_NE(message.find("estimate 3"), std::string::npos) << message;
  }
  est.poses = straightLine(4, 2.0);
  const AssociatedPoses pairs = associateTrajectories(gt, est);
  EXPECT_FALSE(pairs.by_timestamp);
  EXPECT_EQ(pairs.estimate[3].translation().z(), 6.0);
}

TEST(TrajectoryAssociation, EmptyIsAnError) {
  Trajectory empty, one;
  one.poses = straightLine(1, 1.0);
  EXPECT_THROW(associateTrajectories(empty, one), std::invalid_argument);
  EXPECT_THROW(associateTrajectories(one, empty), std::invalid_argument);
}

TEST(TrajectoryAssociation, MatchTimestampsTakesTheEarlierOfTwoEquallyNearStamps) {
  std::vector<std::size_t> a, b;
  matchTimestamps({1.0}, {0.5, 1.5}, 0.5, &a, &b);  // exact binary fractions: a true tie
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0], 0u);
}

}  // namespace
}  // namespace pidloc::eval
