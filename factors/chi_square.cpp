#include "pidloc/factors/chi_square.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pidloc {
namespace {

constexpr double kEpsilon = 1e-15;
constexpr int kMaxTerms = 1000;

double lowerGammaSeries(double a, double x) {
  // P(a, x) = x^a e^-x / Gamma(a + 1) * sum_n x^n / ((a + 1) ... (a + n)).
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEpsilon) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double upperGammaContinuedFraction(double a, double x) {
  // Q(a, x) by the modified Lentz method (Numerical Recipes, gcf).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxTerms; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEpsilon) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double regularizedLowerGamma(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) {
    throw std::invalid_argument("regularizedLowerGamma: expected a > 0 and x >= 0, got a = " +
                                std::to_string(a) + ", x = " + std::to_string(x));
  }
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? lowerGammaSeries(a, x) : 1.0 - upperGammaContinuedFraction(a, x);
}

double inverseRegularizedLowerGamma(double a, double p) {
  if (!(a > 0.0) || !(p >= 0.0 && p < 1.0)) {
    throw std::invalid_argument(
        "inverseRegularizedLowerGamma: expected a > 0 and 0 <= p < 1, got a = " +
        std::to_string(a) + ", p = " + std::to_string(p));
  }
  if (p == 0.0) return 0.0;
  // Bracket [lo, hi] with P(lo) < p <= P(hi); P is increasing in x.
  double lo = 0.0, hi = std::max(1.0, a);
  while (regularizedLowerGamma(a, hi) < p) hi *= 2.0;
  double x = 0.5 * (lo + hi);
  const double log_gamma_a = std::lgamma(a);
  for (int i = 0; i < 200; ++i) {
    const double f = regularizedLowerGamma(a, x) - p;
    if (f < 0.0)
      lo = x;
    else
      hi = x;
    const double density = std::exp((a - 1.0) * std::log(x) - x - log_gamma_a);
    double next = density > 0.0 ? x - f / density : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    if (std::abs(next - x) <= 1e-14 * std::max(1.0, x)) return next;
    x = next;
  }
  return x;
}

double chiSquareQuantile(int dof, double p) {
  if (dof <= 0) {
    throw std::invalid_argument("chiSquareQuantile: expected dof >= 1, got " + std::to_string(dof));
  }
  return 2.0 * inverseRegularizedLowerGamma(0.5 * dof, p);
}

ChiSquareGate::ChiSquareGate(int dof, double confidence)
    : dof_(dof), confidence_(confidence), threshold_(0.0) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("ChiSquareGate: expected a confidence in (0, 1), got " +
                                std::to_string(confidence));
  }
  threshold_ = chiSquareQuantile(dof, confidence);
}

}  // namespace pidloc
