#pragma once
// gtsam::noiseModel::Robust: a Gaussian noise model whose whitened error goes through an
// m-estimator. A RobustNoise with MEstimator::none() is the plain Gaussian model, which lets
// every factor hold one noise type.

#include "pidloc/factors/gaussian_noise.h"
#include "pidloc/factors/m_estimator.h"

namespace pidloc {

template <int Dim>
class RobustNoise {
 public:
  using Vector = typename GaussianNoise<Dim>::Vector;

  // Implicit on purpose: a Gaussian model is a robust model with the quadratic loss.
  RobustNoise(const GaussianNoise<Dim>& gaussian,  // NOLINT(google-explicit-constructor)
              const MEstimator& estimator = MEstimator::none())
      : gaussian_(gaussian), estimator_(estimator) {}

  const GaussianNoise<Dim>& gaussian() const { return gaussian_; }
  const MEstimator& estimator() const { return estimator_; }
  bool isRobust() const { return estimator_.kind() != MEstimator::Kind::kNone; }

  Vector whiten(const Vector& error) const { return gaussian_.whiten(error); }
  // rho(|S e|): the robust cost of an unwhitened error.
  double loss(const Vector& error) const { return estimator_.loss(whiten(error).norm()); }
  double weight(const Vector& error) const { return estimator_.weight(whiten(error).norm()); }
  std::unique_ptr<ceres::LossFunction> makeCeresLoss() const { return estimator_.makeCeresLoss(); }

 private:
  GaussianNoise<Dim> gaussian_;
  MEstimator estimator_;
};

}  // namespace pidloc
