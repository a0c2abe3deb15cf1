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
//
// The gate is only as honest as P. A prediction carried by odometry has the odometry's
// covariance in it, and an odometry covariance that is too small makes P too small, S too small
// and d^2 too large: good measurements fail the gate. Measured, a too-small odometry covariance
// made the gate reject 261 of 320 good fixes. So check the odometry covariance before trusting
// the gate: its NEES (e^T Sigma^-1 e of the odometry's error against ground truth, per degree
// of freedom, averaged over a drive) is 1 when it is honest; where it is k > 1, inflate the
// odometry covariance by k.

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
