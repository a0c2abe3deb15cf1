#include "pidloc/frontend/pidloc/start_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace pidloc {
namespace {

TEST(StartSearch, StartsRingTheGivenOneFromStraightAheadWithItsYaw) {
  const Pose2 start{100.0, -50.0, M_PI / 2};  // heading north
  const std::vector<Pose2> starts = searchStarts(StartSearch{{10.0, 20.0}, 4, 2.0}, start);
  ASSERT_EQ(starts.size(), 9u);
  EXPECT_DOUBLE_EQ(starts[0].x, start.x);
  EXPECT_DOUBLE_EQ(starts[0].y, start.y);
  // Ahead (north), then left (west), behind, right: a quarter turn each.
  const double expected[4][2] = {{100.0, -40.0}, {90.0, -50.0}, {100.0, -60.0}, {110.0, -50.0}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(starts[k + 1].x, expected[k][0], 1e-9) << k;
    EXPECT_NEAR(starts[k + 1].y, expected[k][1], 1e-9) << k;
    EXPECT_DOUBLE_EQ(starts[k + 1].yaw, start.yaw);
    // The second circle, the same bearings twice as far.
    EXPECT_NEAR(starts[k + 5].x - start.x, 2 * (expected[k][0] - start.x), 1e-9) << k;
    EXPECT_NEAR(starts[k + 5].y - start.y, 2 * (expected[k][1] - start.y), 1e-9) << k;
  }
  EXPECT_EQ(searchStarts(StartSearch{}, start).size(), 1u) << "no circle: no search";
  EXPECT_FALSE(StartSearch{}.enabled());
}

TEST(StartSearch, TheEstimateMostOthersAgreeWithIsChosenAndTiesKeepTheEarlier) {
  // Three end together (the truth gathers them), two end apart where their starts led them.
  const std::vector<Pose2> estimates{
      {15.0, 3.0, 0.0}, {0.4, 0.1, 0.0}, {-9.0, 7.0, 0.0}, {0.0, -0.5, 0.0}, {-0.6, 0.3, 0.0}};
  const SearchChoice choice = mostAgreedEstimate(estimates, 1.5);
  EXPECT_EQ(choice.agreeing, 3);
  EXPECT_TRUE(choice.index == 1 || choice.index == 3 || choice.index == 4);
  EXPECT_EQ(choice.index, 1u) << "the earliest of the agreeing ones";
  // No two agree: the given start's estimate stands.
  const SearchChoice alone = mostAgreedEstimate({{5.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}, 1.0);
  EXPECT_EQ(alone.index, 0u);
  EXPECT_EQ(alone.agreeing, 1);
  // A tighter agreement splits the cluster: 1 and 3 are 0.72 m apart, 4 is 1.0 m or more from both.
  EXPECT_EQ(mostAgreedEstimate(estimates, 0.95).agreeing, 2);
  EXPECT_THROW(mostAgreedEstimate({}, 1.0), std::invalid_argument);
}

TEST(StartSearch, CandidatesAreTheMostAgreedPlacesApartFromEachOther) {
  // A cluster of three at the origin, one of two at (10, 0), a lone estimate beside the first
  // cluster (1.2 m off it) and one far off.
  const std::vector<Pose2> estimates{{30.0, 0.0, 0.0}, {10.0, 0.0, 0.0}, {0.0, 0.0, 0.0},
                                     {0.2, 0.0, 0.0},  {10.3, 0.0, 0.0}, {-0.2, 0.1, 0.0},
                                     {0.0, 1.2, 0.0}};
  const std::vector<SearchChoice> all = distinctCandidates(estimates, 0.5, 2.0, 10);
  ASSERT_EQ(all.size(), 3u) << "the estimate 1.2 m from the first place is not another place";
  EXPECT_EQ(all[0].index, 2u);
  EXPECT_EQ(all[0].agreeing, 3);
  EXPECT_EQ(all[1].index, 1u);
  EXPECT_EQ(all[1].agreeing, 2);
  EXPECT_EQ(all[2].index, 0u);
  EXPECT_EQ(all[2].agreeing, 1);
  const SearchChoice first = mostAgreedEstimate(estimates, 0.5);
  EXPECT_EQ(first.index, all[0].index);
  EXPECT_EQ(distinctCandidates(estimates, 0.5, 2.0, 2).size(), 2u) << "at most count";
  // Closer places count as distinct when distinct_m is smaller: the lone estimate by the cluster.
  const std::vector<SearchChoice> close = distinctCandidates(estimates, 0.5, 1.0, 10);
  ASSERT_EQ(close.size(), 4u);
  EXPECT_EQ(close[3].index, 6u);
  EXPECT_THROW(distinctCandidates({}, 0.5, 2.0, 2), std::invalid_argument);
}

TEST(StartSearch, TheVerifiedCandidateWeighsVotesAgainstTheNextStagesCovariance) {
  // The most agreed place, where the next stage is unsure (det 1), and a place with two votes
  // fewer where it is sure (det e^-2: log det -2).
  auto candidate = [](int agreeing, double variance) {
    return SearchCandidate{SearchChoice{0, agreeing}, Pose2{},
                           Eigen::Vector3d(variance, variance, 0.01).asDiagonal().toDenseMatrix()};
  };
  const std::vector<SearchCandidate> candidates{candidate(5, 1.0), candidate(3, std::exp(-1.0))};
  EXPECT_EQ(verifiedCandidate(candidates, 2.0), 1u) << "3 + 2 x 2 > 5";
  EXPECT_EQ(verifiedCandidate(candidates, 0.5), 0u) << "3 + 0.5 x 2 < 5";
  EXPECT_EQ(verifiedCandidate({candidate(4, 0.5), candidate(4, 0.5)}, 2.0), 0u)
      << "a tie keeps the earlier (the more agreed)";
  // Without a covariance (a next stage with no covariance head) the votes decide alone.
  std::vector<SearchCandidate> without = candidates;
  without[1].covariance.reset();
  EXPECT_EQ(verifiedCandidate(without, 2.0), 0u);
  EXPECT_THROW(verifiedCandidate({}, 2.0), std::invalid_argument);
}

TEST(StartSearch, ValuesOutOfRangeAreRefusedByName) {
  EXPECT_THROW(validate(StartSearch{{10.0}, 0, 2.0}), std::invalid_argument);
  EXPECT_THROW(validate(StartSearch{{10.0, 0.0}, 8, 2.0}), std::invalid_argument);
  EXPECT_THROW(validate(StartSearch{{10.0}, 8, -1.0}), std::invalid_argument);
  EXPECT_NO_THROW(validate(StartSearch{}));
  EXPECT_THROW(validate(StartSearch{{10.0}, 8, 1.0, 0}), std::invalid_argument);
  EXPECT_THROW(validate(StartSearch{{10.0}, 8, 1.0, 2, -1.0}), std::invalid_argument);
  EXPECT_THROW(validate(StartSearch{{10.0}, 8, 1.0, 2, 2.0, -1.0}), std::invalid_argument);
  try {
    validate(StartSearch{{10.0}, 8, 0.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("agree_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pidloc
