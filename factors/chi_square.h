#pragma once
// Chi-square quantiles and the Mahalanobis gate built on them.
//
// The quantile is computed exactly (to ~1e-12) by inverting the regularized lower incomplete
// gamma function: chi2_k(p) = 2 * P^-1(k / 2, p). Closed-form approximations such as
// Wilson-Hilferty are off in the second decimal for small k, which moves the gate visibly.

namespace pidloc {

// P(a, x) = gamma(a, x) / Gamma(a), a > 0, x >= 0 (series below a + 1, continued fraction above).
double regularizedLowerGamma(double a, double x);
// The x >= 0 with P(a, x) = p, 0 <= p < 1 (Newton steps kept inside a shrinking bisection bracket).
double inverseRegularizedLowerGamma(double a, double p);
// The p-quantile of the chi-square distribution with `dof` degrees of freedom.
double chiSquareQuantile(int dof, double p);

// Accepts an error whose squared Mahalanobis distance is within the `confidence` quantile.
class ChiSquareGate {
 public:
  ChiSquareGate(int dof, double confidence);
  int dof() const { return dof_; }
  double confidence() const { return confidence_; }
  double threshold() const { return threshold_; }
  bool accepts(double mahalanobis_squared) const { return mahalanobis_squared <= threshold_; }

 private:
  int dof_;
  double confidence_;
  double threshold_;
};

}  // namespace pidloc
