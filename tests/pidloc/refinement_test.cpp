// The refinement figures: a localizer that echoes its start has slope 1, an independent one
// slope 0; improvement fractions and bins count what they say.
#include "pidloc/frontend/pidloc/refinement.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "pidloc/frontend/pidloc/localization_metrics.h"

namespace pidloc {
namespace {

std::vector<RefinementSample> samples(double echo, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> start(-5.0, 5.0);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<RefinementSample> out;
  for (int i = 0; i < 4000; ++i) {
    RefinementSample s;
    s.start_error = {start(rng), start(rng)};
    s.final_error = echo * s.start_error + Eigen::Vector2d(n(rng), n(rng));
    out.push_back(s);
  }
  return out;
}

TEST(Refinement, AnEchoHasSlopeOneAndAnIndependentMeasurementSlopeZero) {
  const Refinement echo = refinement(samples(1.0, 0.3, 1));
  EXPECT_NEAR(echo.slope, 1.0, 0.02);
  EXPECT_GT(echo.correlation, 0.95);
  EXPECT_NEAR(echo.final_median_m, echo.start_median_m, 0.1);

  const Refinement independent = refinement(samples(0.0, 0.5, 2));
  EXPECT_NEAR(independent.slope, 0.0, 0.03);
  EXPECT_NEAR(independent.correlation, 0.0, 0.03);
  EXPECT_GT(independent.improved_fraction_above_1m, 0.97);

  const Refinement halfway = refinement(samples(0.5, 0.0, 3));
  EXPECT_NEAR(halfway.slope, 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(halfway.improved_fraction, 1.0);
}

TEST(Refinement, BinsCountTheirStartsAndWhatImproved) {
  std::vector<RefinementSample> s(4);
  s[0].start_error = {0.5, 0.0};  // bin 0-1: worse
  s[0].final_error = {0.0, 0.7};
  s[1].start_error = {0.0, 1.5};  // bin 1-2: better
  s[1].final_error = {0.2, 0.0};
  s[2].start_error = {3.0, 0.0};  // bin 2-5: worse
  s[2].final_error = {-3.5, 0.0};
  s[3].start_error = {30.0, 0.0};  // beyond the bins: only in the totals
  s[3].final_error = {1.0, 0.0};
  const Refinement r = refinement(s);
  ASSERT_EQ(r.bins.size(), 4u);
  EXPECT_EQ(r.bins[0].samples, 1u);
  EXPECT_DOUBLE_EQ(r.bins[0].improved_fraction, 0.0);
  EXPECT_EQ(r.bins[1].samples, 1u);
  EXPECT_DOUBLE_EQ(r.bins[1].improved_fraction, 1.0);
  EXPECT_EQ(r.bins[2].samples, 1u);
  EXPECT_EQ(r.bins[3].samples, 0u);
  EXPECT_DOUBLE_EQ(r.improved_fraction, 0.5);
  EXPECT_DOUBLE_EQ(r.improved_fraction_above_1m, 2.0 / 3.0);
  const nlohmann::json j = nlohmann::json::parse(refinementJson(r));
  EXPECT_EQ(j.at("bins").size(), 4u);
  EXPECT_DOUBLE_EQ(j.at("improved_fraction").get<double>(), 0.5);
}

TEST(Refinement, EvalMetricsCarryItWhenEveryFrameHasItsStart) {
  std::vector<FrameError> errors;
  errors.push_back(
      frameError({1.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 1.0, std::nullopt, Pose2{4.0, 0.0, 0.1}));
  errors.push_back(
      frameError({0.0, -0.5, 0.0}, {0.0, 0.0, 0.0}, 1.0, std::nullopt, Pose2{0.0, -2.0, 0.0}));
  const LocalizationMetrics with = summarize(errors);
  ASSERT_TRUE(with.refinement.has_value());
  EXPECT_DOUBLE_EQ(with.refinement->improved_fraction, 1.0);
  EXPECT_DOUBLE_EQ(with.refinement->start_median_m, 3.0);
  EXPECT_NE(toJson(with).find("\"refinement\""), std::string::npos);
  errors.push_back(frameError({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 1.0));
  EXPECT_FALSE(summarize(errors).refinement.has_value());
}

}  // namespace
}  // namespace pidloc
