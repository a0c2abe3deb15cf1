#pragma once
// The chi-square gate of a unary factor (a fix, a gravity or a height reading) against a
// predicted pose, for a filter or a graph of the user's own, as the sliding-window smoother
// gates its measurements.
//
// Measured: the factor's error e at the predicted pose x^, its Jacobian H = de/dd in pidloc's
// tangent, and its noise covariance R (the Gaussian part of its noise model).
// Prediction: x^ with covariance P in the same tangent (poseMarginalCovariance(), or a filter's).
// Innovation covariance S = H P H^T + R; for a measurement consistent with the prediction the
// squared Mahalanobis distance d^2 = e^T S^-1 e is chi-square with dim(e) degrees of freedom.
// accepts() compares d^2 with that distribution's `confidence` quantile (0.999: 1 consistent
// measurement in 1000 is rejected; for an x-y-yaw fix the threshold is 16.27).

#include "pidloc/factors/chi_square.h"
#include "pidloc/geometry/lie.h"

namespace pidloc {

struct Innovation {
  double mahalanobis_squared = 0.0;  // d^2 = e^T S^-1 e
  int dof = 0;                       // dim(e)

  bool accepts(double confidence = 0.999) const {
    return ChiSquareGate(dof, confidence).accepts(mahalanobis_squared);
  }
};

// `Factor` is any pidloc unary factor: error(x, &H) and noiseModel() (unary_pose_factor.h).
template <typename Factor>
Innovation innovationOf(const Factor& factor, const Pose3& predicted,
                        const Matrix6d& predicted_covariance) {
  typename Factor::Jacobian h;
  const auto e = factor.error(predicted, &h);
  const auto s =
      (h * predicted_covariance * h.transpose() + factor.noiseModel().gaussian().covariance())
          .eval();
  return {e.dot(s.ldlt().solve(e)), int(e.size())};
}

}  // namespace pidloc
