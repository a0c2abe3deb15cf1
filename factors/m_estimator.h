#pragma once
// Robust m-estimators with gtsam::noiseModel::mEstimator's definitions, and their
// ceres::LossFunction equivalents.
//
// Every threshold k is in whitened units (sigmas of the factor's own noise model). The defaults
// are the constants that keep 95 % of the least-squares efficiency on Gaussian errors: Huber
// 1.345, Cauchy 2.3849, Tukey 4.6851. GTSAM's Cauchy default is 0.1, which down-weights an error
// of one sigma by 100x: a fusion with it behaves as if the fixes were not there.
//
// With r the whitened error norm, GTSAM's cost is rho(r); Ceres' is 0.5 * rho_c(s) with s = r^2.
// Huber(k), Cauchy(k) and Tukey(k) in Ceres (HuberLoss(k), CauchyLoss(k), TukeyLoss(k)) satisfy
// 0.5 rho_c(r^2) = rho(r) exactly, so both back ends minimize the same function.

#include <ceres/loss_function.h>

#include <memory>

namespace pidloc {

class MEstimator {
 public:
  enum class Kind { kNone, kHuber, kCauchy, kTukey };

  static MEstimator none() { return MEstimator(Kind::kNone, 0.0); }
  static MEstimator huber(double k = 1.345) { return MEstimator(Kind::kHuber, k); }
  static MEstimator cauchy(double k = 2.3849) { return MEstimator(Kind::kCauchy, k); }
  static MEstimator tukey(double k = 4.6851) { return MEstimator(Kind::kTukey, k); }

  Kind kind() const { return kind_; }
  double threshold() const { return k_; }

  // rho(r): r^2 / 2 for kNone; GTSAM's loss otherwise.
  double loss(double whitened_norm) const;
  // w(r) = rho'(r) / r, the iteratively-reweighted-least-squares weight (1 for kNone).
  double weight(double whitened_norm) const;
  // The equivalent Ceres loss; nullptr for kNone (Ceres' plain squared loss).
  std::unique_ptr<ceres::LossFunction> makeCeresLoss() const;

 private:
  MEstimator(Kind kind, double k);
  Kind kind_;
  double k_;
};

}  // namespace pidloc
