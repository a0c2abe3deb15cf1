// The fix-error correlation of the run report: white errors carry independent information, a
// shared bias none beyond the first fix, and an AR(1) sequence its textbook correlation time.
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

}  // namespace
}  // namespace pidloc
