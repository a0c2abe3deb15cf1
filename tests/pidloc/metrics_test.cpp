// The cross-view protocol's metrics and the `pidloc eval` JSON keys.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pidloc/frontend/pidloc/localization_metrics.h"

namespace pidloc {
namespace {

TEST(PidlocMetrics, LateralAndLongitudinalInTheGroundTruthVehicleFrame) {
  // Heading north: longitudinal is the north error, lateral the east error.
  const FrameError e = frameError(Pose2{3.0, 4.0, M_PI / 2 + 0.1}, Pose2{0.0, 0.0, M_PI / 2}, 12.0);
  EXPECT_NEAR(e.position_m, 5.0, 1e-12);
  EXPECT_NEAR(e.longitudinal_m, 4.0, 1e-12);
  EXPECT_NEAR(e.lateral_m, 3.0, 1e-12);
  EXPECT_NEAR(e.yaw_deg, 0.1 * 180 / M_PI, 1e-9);
  // Wrapped: 359 degrees apart is 1 degree.
  EXPECT_NEAR(
      frameError(Pose2{0, 0, M_PI - 0.00872665}, Pose2{0, 0, -M_PI + 0.00872665}, 0).yaw_deg, 1.0,
      1e-4);
}

TEST(PidlocMetrics, RecallIsStrictlyBelowTheLimitAndTheCsvHasAFrameALine) {
  EXPECT_EQ(recall({}, 1.0), 0.0);
  EXPECT_NEAR(recall({0.5, 1.0, 2.0, 7.0}, 1.0), 0.25, 1e-12);  // 1.0 is not below 1 m
  EXPECT_NEAR(recall({0.5, 1.0, 2.0, 7.0}, 5.0), 0.75, 1e-12);
  std::vector<FrameError> errors{
      frameError({3.0, 4.0, 0}, {0, 0, 0}, 12.5),
      frameError({0, 1, 0}, {0, 0, 0}, 8, Eigen::Matrix3d::Identity(), Pose2{0, -2, 0.5})};
  EXPECT_EQ(frameErrorsCsv(errors),
            "position_m,lateral_m,longitudinal_m,yaw_deg,latency_ms,nees,start_position_m,"
            "start_yaw_deg,error_x_m,error_y_m,start_error_x_m,start_error_y_m,error_yaw_deg,"
            "start_error_yaw_deg,along_m,across_m,nees_along,nees_across,nees_yaw\n"
            "5.000000,4.000000,3.000000,0.000000,12.500,,,,,,,,,,3.000000,4.000000,,,\n"
            "1.000000,1.000000,0.000000,0.000000,8.000,1.000000,2.000000,28.647890,0.000000,"
            "1.000000,0.000000,-2.000000,0.000000,28.647890,0.000000,1.000000,0.000000,"
            "1.000000,0.000000\n");
  // Signed in the true heading's frame: heading north, an estimate 2 m south and 1 m east is
  // 2 m behind and 1 m to the right.
  const FrameError behind = frameError({1.0, -2.0, M_PI / 2}, {0, 0, M_PI / 2}, 0);
  EXPECT_NEAR(behind.along_m, -2.0, 1e-12);
  EXPECT_NEAR(behind.across_m, -1.0, 1e-12);
}

TEST(PidlocMetrics, JsonHasExactlyTheDesignKeys) {
  std::vector<FrameError> errors{frameError({0.5, 0, 0}, {0, 0, 0}, 10),
                                 frameError({0, 6, 0.2}, {0, 0, 0}, 30)};
  const LocalizationMetrics m = summarize(errors);
  const nlohmann::json j = nlohmann::json::parse(toJson(m));
  EXPECT_EQ(j["samples"], 2);
  EXPECT_NEAR(j["position_error_m"]["mean"].get<double>(), 3.25, 1e-12);
  EXPECT_NEAR(j["position_error_m"]["median"].get<double>(), 3.25, 1e-12);
  EXPECT_NEAR(j["lateral_recall"]["1m"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["lateral_recall"]["5m"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["longitudinal_recall"]["1m"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["longitudinal_recall"]["5m"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["yaw_recall"]["1deg"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["yaw_recall"]["5deg"].get<double>(), 0.5, 1e-12);
  EXPECT_TRUE(j["yaw_error_deg"].contains("mean"));
  EXPECT_TRUE(j["yaw_error_deg"].contains("median"));
  EXPECT_NEAR(j["latency_ms"]["median"].get<double>(), 20.0, 1e-12);
  EXPECT_FALSE(j.contains("nees_mean"));  // no covariance, no covariance keys
  EXPECT_FALSE(j.contains("coverage_95"));
  EXPECT_EQ(j.size(), 7u);
}

TEST(PidlocMetrics, CovarianceKeysWhenEveryFrameHasOne) {
  const Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal();
  const FrameError e = frameError({1, 0, 0}, {0, 0, 0}, 0, cov);
  ASSERT_TRUE(e.nees.has_value());
  EXPECT_NEAR(*e.nees, 1.0, 1e-12);
  const nlohmann::json j = nlohmann::json::parse(toJson(summarize({e})));
  EXPECT_NEAR(j["nees_mean"].get<double>(), 1.0, 1e-12);
  // A covariance diagonal in the estimate's frame (heading 30 deg: 4 m^2 along, 1 m^2 across,
  // (0.1 rad)^2 in yaw) splits the NEES by axis, and the terms sum to it.
  const double yaw = M_PI / 6;
  Eigen::Matrix3d j_axes = Eigen::Matrix3d::Identity();
  j_axes.topLeftCorner<2, 2>() << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  const Eigen::Matrix3d head =
      j_axes * Eigen::Vector3d(4.0, 1.0, 0.01).asDiagonal() * j_axes.transpose();
  const Eigen::Vector2d off = 2.0 * j_axes.topLeftCorner<2, 2>().col(0) +
                              0.5 * j_axes.topLeftCorner<2, 2>().col(1);  // 2 m ahead, 0.5 left
  const FrameError f = frameError({off.x(), off.y(), yaw}, {0, 0, yaw - 0.2}, 0, head);
  ASSERT_TRUE(f.nees_axes.has_value());
  EXPECT_NEAR(f.nees_axes->x(), 1.0, 1e-9);   // (2 m)^2 / 4 m^2
  EXPECT_NEAR(f.nees_axes->y(), 0.25, 1e-9);  // (0.5 m)^2 / 1 m^2
  EXPECT_NEAR(f.nees_axes->z(), 4.0, 1e-9);   // (0.2 rad)^2 / 0.01
  EXPECT_NEAR(f.nees_axes->sum(), *f.nees, 1e-9);
  EXPECT_NEAR(j["coverage_95"].get<double>(), 1.0, 1e-12);
}

TEST(PidlocMetrics, MeanMatchingScaleMakesTheMeanNeesThree) {
  const Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal();
  std::vector<FrameError> errors;
  for (double x : {0.5, 1.0, 2.0, 3.0}) errors.push_back(frameError({x, 0, 0}, {0, 0, 0}, 0, cov));
  const double s = meanMatchingCovarianceScale(errors);
  EXPECT_NEAR(s, (0.25 + 1.0 + 4.0 + 9.0) / 4.0 / 3.0, 1e-12);
  const std::vector<FrameError> scaled = withCovarianceScaled(errors, s);
  double mean = 0.0;
  for (const FrameError& e : scaled) mean += *e.nees / 4.0;
  EXPECT_NEAR(mean, 3.0, 1e-12);
  EXPECT_NEAR(*scaled[3].nees, 9.0 / s, 1e-12);
  EXPECT_EQ(*scaled[3].inside_95, 9.0 / s <= 7.814727903251178);
  errors.push_back(frameError({1, 0, 0}, {0, 0, 0}, 0));
  EXPECT_THROW(meanMatchingCovarianceScale(errors), std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
