// The fix-error correlation of the run report: white errors carry independent information, a
// shared bias none beyond the first fix, and an AR(1) sequence its textbook correlation time.
// The online consistency splits its NEES into the axes of the true heading.
#include "pidloc/pipeline/run_report.h"

#include <gtest/gtest.h>

#include <random>

namespace pidloc {
namespace {

TEST(ErrorCorrelation, WhiteErrorsHaveCorrelationTimeOne) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector2d> errors;
  for (int k = 0; k < 20000; ++k) errors.emplace_back(n(rng), n(rng));
  const ErrorCorrelation c = errorCorrelation(errors, 10);
  ASSERT_EQ(c.rho.size(), 10u);
  for (double rho : c.rho) EXPECT_NEAR(rho, 0.0, 0.03);
  EXPECT_LT(c.integrated_time, 1.1);
}

TEST(ErrorCorrelation, ABiasSharedByEveryFixIsFullyCorrelated) {
  const std::vector<Eigen::Vector2d> errors(100, Eigen::Vector2d(2.0, -1.0));
  const ErrorCorrelation c = errorCorrelation(errors, 5);
  for (std::size_t l = 0; l < c.rho.size(); ++l)
    EXPECT_NEAR(c.rho[l], 1.0 - (l + 1) / 100.0, 1e-12);
  EXPECT_GT(c.integrated_time, 10.0);
}

TEST(ErrorCorrelation, AnAutoregressiveSequenceHasItsTextbookTime) {
  // e_k = phi e_{k-1} + w_k: rho(l) = phi^l, tau = (1 + phi) / (1 - phi) = 3 for phi = 0.5.
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector2d> errors{Eigen::Vector2d::Zero()};
  for (int k = 0; k < 40000; ++k)
    errors.push_back(0.5 * errors.back() + Eigen::Vector2d(n(rng), n(rng)));
  const ErrorCorrelation c = errorCorrelation(errors, 20);
  EXPECT_NEAR(c.rho[0], 0.5, 0.02);
  EXPECT_NEAR(c.rho[1], 0.25, 0.02);
  EXPECT_NEAR(c.integrated_time, 3.0, 0.2);
}

TEST(OnlineConsistency, EachAxisIsWhitenedInTheTrueHeadingsFrame) {
  // Driving north (yaw 90 deg): along the road is the map's y. The estimate is 2 m ahead and
  // 0.5 m to the left (map -x) of the truth, 0.01 rad off in yaw; the covariance says 4 m along
  // (map y), 1 m across (map x), 0.01 rad in yaw.
  const double yaw = M_PI / 2.0;
  const Pose3 truth = toPose3(Pose2{10.0, 20.0, yaw});
  FusionFrame frame;
  frame.online_pose = toPose3(Pose2{9.5, 22.0, yaw + 0.01});
  frame.online_covariance = Matrix6d::Identity();
  frame.online_covariance(0, 0) = 1.0;   // map x: across
  frame.online_covariance(1, 1) = 16.0;  // map y: along
  frame.online_covariance(5, 5) = 1e-4;  // yaw
  const nlohmann::json c = onlineConsistencyToJson({frame}, {truth});
  EXPECT_EQ(c["frames"], 1);
  EXPECT_NEAR(c["nees_along_mean"].get<double>(), 4.0 / 16.0, 1e-9);
  EXPECT_NEAR(c["nees_across_mean"].get<double>(), 0.25 / 1.0, 1e-9);
  EXPECT_NEAR(c["nees_yaw_mean"].get<double>(), 1.0, 1e-6);
  // The covariance is diagonal in the heading's axes, so the axes add up to the whole NEES.
  EXPECT_NEAR(c["nees_mean"].get<double>(), 0.25 + 0.25 + 1.0, 1e-6);
}

TEST(OnlineCsv, WritesTheSigmasAndTheErrorInTheHeadingsAxes) {
  FusionFrame frame;
  frame.index = 0;
  frame.time = 1.5;
  frame.online_pose = toPose3(Pose2{9.5, 22.0, M_PI / 2.0});
  frame.online_covariance = Matrix6d::Identity();
  frame.online_covariance(1, 1) = 16.0;
  const std::vector<Pose3> truth{toPose3(Pose2{10.0, 20.0, M_PI / 2.0})};
  const std::string csv = onlineCsv({frame}, &truth);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "frame,time,x,y,yaw_deg,sigma_x,sigma_y,sigma_yaw_deg,error_along_m,error_across_m,"
            "error_yaw_deg,nees");
  // 2 m ahead (along), 0.5 m to the left (across); sigma 1 m in x, 4 m in y, 1 rad in yaw.
  const std::string row = csv.substr(header.size() + 1);
  EXPECT_EQ(row.substr(0, row.find(",2.000,0.500")),
            "0,1.500000,9.500,22.000,90.000,1.0000,4.0000,57.2958");
  EXPECT_NE(row.find(",2.000,0.500,0.0000,0.5000\n"), std::string::npos) << row;
  // Without the truth the error columns are left out.
  EXPECT_EQ(onlineCsv({frame}, nullptr).find("error_along_m"), std::string::npos);
}

}  // namespace
}  // namespace pidloc
