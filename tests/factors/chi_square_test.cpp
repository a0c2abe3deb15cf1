#include "pidloc/factors/chi_square.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace pidloc {
namespace {

TEST(ChiSquare, QuantilesMatchTables) {
  // Reference values from standard chi-square tables (and scipy.stats.chi2.ppf).
  EXPECT_NEAR(chiSquareQuantile(3, 0.95), 7.814727903251178, 1e-9);
  EXPECT_NEAR(chiSquareQuantile(6, 0.95), 12.591587243743977, 1e-9);
  EXPECT_NEAR(chiSquareQuantile(3, 0.99), 11.344866730144373, 1e-9);
  EXPECT_NEAR(chiSquareQuantile(6, 0.99), 16.811893829770927, 1e-9);
  EXPECT_NEAR(chiSquareQuantile(1, 0.95), 3.841458820694124, 1e-9);
  EXPECT_NEAR(chiSquareQuantile(2, 0.5), 2.0 * std::log(2.0), 1e-12);
  EXPECT_NEAR(chiSquareQuantile(3, 0.001), 0.024297586, 1e-8);
}

TEST(ChiSquare, RegularizedGammaInvertsItsInverse) {
  for (double a : {0.5, 1.5, 3.0, 10.0, 50.0}) {
    for (double p : {1e-6, 0.01, 0.3, 0.5, 0.9, 0.999999}) {
      EXPECT_NEAR(regularizedLowerGamma(a, inverseRegularizedLowerGamma(a, p)), p, 1e-12);
    }
  }
  // P(1, x) = 1 - exp(-x).
  EXPECT_NEAR(regularizedLowerGamma(1.0, 2.0), 1.0 - std::exp(-2.0), 1e-14);
}

TEST(ChiSquare, GateAcceptsInsideAndRejectsOutside) {
  const ChiSquareGate gate(3, 0.95);
  EXPECT_NEAR(gate.threshold(), 7.8147, 1e-4);
  EXPECT_TRUE(gate.accepts(7.8));
  EXPECT_FALSE(gate.accepts(7.9));
}

TEST(ChiSquare, RejectsBadArguments) {
  EXPECT_THROW(chiSquareQuantile(0, 0.95), std::invalid_argument);
  EXPECT_THROW(chiSquareQuantile(3, 1.0), std::invalid_argument);
  EXPECT_THROW(ChiSquareGate(3, 0.0), std::invalid_argument);
  EXPECT_THROW(regularizedLowerGamma(-1.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
