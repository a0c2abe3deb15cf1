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
  EXPECT_EQ(StartSearch({{10.0, 20.0}, 4, 2.0}).size(), 9u);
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

TEST(StartSearch, ValuesOutOfRangeAreRefusedByName) {
  EXPECT_THROW(validate(StartSearch{{10.0}, 0, 2.0}), std::invalid_argument);
  EXPECT_THROW(validate(StartSearch{{10.0, 0.0}, 8, 2.0}), std::invalid_argument);
  EXPECT_THROW(validate(StartSearch{{10.0}, 8, -1.0}), std::invalid_argument);
  EXPECT_NO_THROW(validate(StartSearch{}));
  try {
    validate(StartSearch{{10.0}, 8, 0.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("agree_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pidloc
