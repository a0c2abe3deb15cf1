#include "pidloc/factors/m_estimator.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc {

MEstimator::MEstimator(Kind kind, double k) : kind_(kind), k_(k) {
  if (kind != Kind::kNone && !(std::isfinite(k) && k > 0.0)) {
    throw std::invalid_argument("MEstimator: expected a finite threshold k > 0, got " +
                                std::to_string(k));
  }
}

double MEstimator::loss(double r) const {
  const double a = std::abs(r);
  switch (kind_) {
    case Kind::kNone:
      return 0.5 * a * a;
    case Kind::kHuber:
      return a <= k_ ? 0.5 * a * a : k_ * a - 0.5 * k_ * k_;
    case Kind::kCauchy:
      return 0.5 * k_ * k_ * std::log1p(a * a / (k_ * k_));
    case Kind::kTukey: {
      if (a > k_) return k_ * k_ / 6.0;
      const double t = 1.0 - a * a / (k_ * k_);
      return k_ * k_ / 6.0 * (1.0 - t * t * t);
    }
  }
  return 0.0;
}

double MEstimator::weight(double r) const {
  const double a = std::abs(r);
  switch (kind_) {
    case Kind::kNone:
      return 1.0;
    case Kind::kHuber:
      return a <= k_ ? 1.0 : k_ / a;
    case Kind::kCauchy:
      return 1.0 / (1.0 + a * a / (k_ * k_));
    case Kind::kTukey: {
      if (a > k_) return 0.0;
      const double t = 1.0 - a * a / (k_ * k_);
      return t * t;
    }
  }
  return 1.0;
}

std::unique_ptr<ceres::LossFunction> MEstimator::makeCeresLoss() const {
  switch (kind_) {
    case Kind::kNone:
      return nullptr;
    case Kind::kHuber:
      return std::make_unique<ceres::HuberLoss>(k_);
    case Kind::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(k_);
    case Kind::kTukey:
      return std::make_unique<ceres::TukeyLoss>(k_);
  }
  return nullptr;
}

}  // namespace pidloc
