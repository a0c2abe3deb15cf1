// The hypothesis grid (pipeline/hypothesis_grid.h): searches that say where the car is across the
// road, weighed against every rigid correction of the odometry's chain since the loss.
#include "pidloc/pipeline/hypothesis_grid.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace pidloc {
namespace {

constexpr double kDegree = M_PI / 180.0;

// A kidnapped window's doubt: 20 m and 10 deg.
Eigen::Matrix3d kidnapped() {
  return Eigen::Vector3d(400.0, 400.0, std::pow(10.0 * kDegree, 2)).asDiagonal();
}

// A drive along `headings` (one per metre) from the anchor, the truth the reference moved by
// (d, psi) about the anchor. A search every `every` metres finds the truth across the heading
// of the reference (the window's prediction here) and keeps the reference's along-road position,
// with `across_error(search)` added across.
struct Drive {
  Pose2 anchor{100.0, 200.0, 0.0};
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  double psi = 0.0;

  Pose2 truthOf(const Pose2& reference) const {
    const Eigen::Vector2d p =
        anchor.translation() + d +
        Eigen::Rotation2Dd(psi) * (reference.translation() - anchor.translation());
    return {p.x(), p.y(), wrapAngle(reference.yaw + psi)};
  }

  template <typename AcrossError>
  Pose2 run(HypothesisGrid* grid, const std::vector<double>& headings, int every,
            AcrossError across_error) const {
    Pose2 reference = anchor;
    int searches = 0;
    for (std::size_t i = 0; i < headings.size(); ++i) {
      if (i > 0) {
        const Pose2 motion{1.0, 0.0, wrapAngle(headings[i] - headings[i - 1])};
        const Eigen::Vector2d step = Eigen::Rotation2Dd(reference.yaw) * motion.translation();
        reference = {reference.x + step.x(), reference.y + step.y(),
                     wrapAngle(reference.yaw + motion.yaw)};
        grid->addMotion(motion);
      }
      if (i % every != 0) continue;
      const Eigen::Vector2d across(-std::sin(reference.yaw), std::cos(reference.yaw));
      const double offset = across.dot(truthOf(reference).translation() - reference.translation()) +
                            across_error(searches++);
      const Eigen::Vector2d found = reference.translation() + offset * across;
      grid->addSearch({found.x(), found.y(), reference.yaw}, reference.yaw);
    }
    return reference;
  }
};

std::vector<double> straight(int metres) {
  return std::vector<double>(metres, 0.0);
}

TEST(HypothesisGrid, ASpansTheWindowsDoubtWithinItsLimits) {
  const HypothesisGridConfig config;  // 1 m, 0.5 deg; 3 sigmas within [20, 45] m, [5, 15] deg
  const HypothesisGrid wide(config, {}, {}, kidnapped());
  EXPECT_EQ(wide.size(), std::size_t(91 * 91 * 61));
  const HypothesisGrid sure(config, {}, {},
                            Eigen::Vector3d(1.0, 1.0, std::pow(kDegree, 2)).asDiagonal());
  EXPECT_EQ(sure.size(), std::size_t(41 * 41 * 21));
}

TEST(HypothesisGrid, SearchesPlaceTheCarAcrossAStraightRoadAndNotAlongIt) {
  const HypothesisGridConfig config;
  HypothesisGrid grid(config, {}, Drive{}.anchor, kidnapped());
  Drive drive;
  drive.d = {3.0, 8.0};  // 8 m across (north of) an eastbound road, 3 m along it
  const Pose2 now = drive.run(&grid, straight(81), 10, [](int) { return 0.0; });
  const HypothesisGrid::Estimate estimate = grid.estimate();
  const Pose2 truth = drive.truthOf(now);
  EXPECT_EQ(grid.searches(), 9);
  EXPECT_GT(estimate.mass, 0.9);
  EXPECT_NEAR(estimate.pose.y, truth.y, 0.5);
  EXPECT_NEAR(estimate.pose.yaw, truth.yaw, 1.0 * kDegree);
  EXPECT_LT(std::sqrt(estimate.covariance(1, 1)), 1.0);
  // Along the road the searches said nothing: the estimate keeps the prior's doubt there.
  EXPECT_GT(std::sqrt(estimate.covariance(0, 0)), 10.0);
}

TEST(HypothesisGrid, TheHypothesisMostSearchesAgreeWithWinsHoweverLateTheyCome) {
  const HypothesisGridConfig config;
  Drive drive;  // the truth is the reference: the window is right
  // Five look-alikes in a row, 11 m across, then good searches.
  const auto lookalikes_first = [](int k) { return k < 5 ? 11.0 : 0.0; };
  HypothesisGrid early(config, {}, drive.anchor, kidnapped());
  drive.run(&early, straight(41), 10, lookalikes_first);  // searches 0-4: all five look-alikes
  EXPECT_NEAR(early.estimate().mode.y, drive.anchor.y + 11.0, 1.5);

  HypothesisGrid late(config, {}, drive.anchor, kidnapped());
  const Pose2 now = drive.run(&late, straight(141), 10, lookalikes_first);  // then ten good ones
  const HypothesisGrid::Estimate estimate = late.estimate();
  EXPECT_NEAR(estimate.pose.y, drive.truthOf(now).y, 1.0);
  EXPECT_GT(estimate.mass, 0.9);
}

TEST(HypothesisGrid, ABendPinsBothAxesAndTheYaw) {
  const HypothesisGridConfig config;
  Drive drive;
  drive.d = {-12.0, 7.0};
  drive.psi = 3.0 * kDegree;
  std::vector<double> headings = straight(100);
  for (int i = 0; i < 20; ++i) headings.push_back((i + 1) * 4.5 * kDegree);  // a 90 deg left turn
  for (int i = 0; i < 80; ++i) headings.push_back(90.0 * kDegree);
  HypothesisGrid grid(config, {}, drive.anchor, kidnapped());
  // Searches a little noisy across the road (+-0.5 m, alternating).
  const Pose2 now = drive.run(&grid, headings, 10, [](int k) { return k % 2 ? 0.5 : -0.5; });
  const HypothesisGrid::Estimate estimate = grid.estimate();
  const Pose2 truth = drive.truthOf(now);
  EXPECT_GT(estimate.mass, 0.9);
  EXPECT_NEAR(estimate.pose.x, truth.x, 1.5);
  EXPECT_NEAR(estimate.pose.y, truth.y, 1.5);
  EXPECT_NEAR(estimate.pose.yaw, truth.yaw, 1.0 * kDegree);
  EXPECT_LT(std::sqrt(estimate.covariance(0, 0)), 1.5);
  EXPECT_LT(std::sqrt(estimate.covariance(1, 1)), 1.5);
  // The reference itself, about 21 m off, is far outside the estimate.
  const Eigen::Vector2d e = now.translation() - estimate.pose.translation();
  EXPECT_GT(e.dot(estimate.covariance.topLeftCorner<2, 2>().inverse() * e), 16.0);
}

// A truth beyond the grid puts the mode on its edge, and the verdict says so; a non-finite
// search changes nothing; a grid too large to hold is refused.
TEST(HypothesisGrid, SaysWhenItsModeIsOnItsEdgeAndIgnoresWhatItCannotHold) {
  HypothesisGridConfig narrow;
  narrow.min_extent_m = narrow.max_extent_m = 5.0;  // +-5 m, whatever the prior
  Drive drive;
  drive.d = {0.0, 12.0};  // 12 m across the road: outside
  HypothesisGrid grid(narrow, {}, drive.anchor, kidnapped());
  drive.run(&grid, straight(41), 10, [](int) { return 0.0; });
  const HypothesisGrid::Estimate outside = grid.estimate();
  EXPECT_TRUE(outside.at_edge);  // (rotations about the anchor bring part of the 12 m within)

  HypothesisGrid inside(HypothesisGridConfig{}, {}, drive.anchor, kidnapped());
  drive.run(&inside, straight(41), 10, [](int) { return 0.0; });
  const HypothesisGrid::Estimate before = inside.estimate();
  EXPECT_FALSE(before.at_edge);
  inside.addSearch({std::nan(""), 0.0, 0.0}, 0.0);
  EXPECT_EQ(inside.searches(), 5);
  EXPECT_EQ(inside.estimate().pose.y, before.pose.y);

  HypothesisGridConfig huge;
  huge.cell_m = 0.05;
  huge.max_extent_m = 500.0;
  EXPECT_THROW(HypothesisGrid(huge, {}, {}, Eigen::Vector3d(1e6, 1e6, 0.1).asDiagonal()),
               std::invalid_argument);
}

TEST(HypothesisGrid, PlanarCovarianceKeepsXYAndTheRotationAboutZ) {
  Matrix6d c = Matrix6d::Zero();
  c(0, 0) = 1.0;
  c(1, 1) = 2.0;
  c(5, 5) = 3.0;
  c(0, 5) = 0.5;
  c(5, 0) = 0.3;
  c(2, 2) = c(3, 3) = c(4, 4) = 9.0;
  const Eigen::Matrix3d p = planarCovariance(c);
  EXPECT_EQ(p(0, 0), 1.0);
  EXPECT_EQ(p(1, 1), 2.0);
  EXPECT_EQ(p(2, 2), 3.0);
  EXPECT_NEAR(p(0, 2), 0.4, 1e-12);
  EXPECT_NEAR(p(2, 0), 0.4, 1e-12);
}

}  // namespace
}  // namespace pidloc
