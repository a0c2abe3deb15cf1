#pragma once
// What a PIDLoc fix really measures, and the factor that says so.
//
// On drives the network never saw, a fix m does not land independently of where it started.
// Regressing its error on its prediction's error (run_report.h's fix_refinement) gives
//   m - x = s (p - x) + n,                                                       (1)
// x the true pose, p the prediction the tile was cut around, s the echo slope (0: independent,
// 1: the fix repeats the prediction) and n the residual. A window that takes m as a measurement
// of x with the network's covariance Sigma counts the prediction twice, so it follows its own
// drift. Solving (1) for x gives the measurement the fix does make,
//   z = p + (m - p) / (1 - s) = x + n / (1 - s),                                 (2)
// the innovation m - p scaled up by 1 / (1 - s), with the noise n / (1 - s).
// The residuals of consecutive fixes are correlated along the road (an ambiguous stretch fools
// several fixes the same way): with correlation rho(k) between fixes k apart, the mean of N of
// them varies as that of N / tau independent ones, tau = 1 + 2 sum_k rho(k) (the integrated
// correlation time, run_report.h's fix_error_correlation). A window that keeps N fixes through
// its marginal prior weighs them right when each carries Sigma tau. With kappa the residuals'
// mean squared whitened error per axis (the network's covariance scale on such drives),
//   Sigma_z = kappa tau J Sigma J^T,   J = diag(1/(1-s), 1/(1-s), 1/(1-s_yaw)).  (3)
// s, s_yaw and kappa tau are fitted on calibration drives (tools/fix_error_model.py), never on
// the drives a result is reported for. s = 0 and kappa tau = 1 give the network's fix unchanged.
//
// kappa cannot be estimated online from the innovations (covariance matching, Mehra 1972:
// E[nu nu^T] = P + kappa C for a fix independent of its prediction). A fix that echoes its
// prediction has nu = m - p = (s - 1)(p - x) + n, so the innovations stay small however far
// both are from the truth. Tried and not adopted (kappa averaged over 30 fixes, tau 5 and 10):
// on a calibration drive the estimate fell to 0.1-0.4 within a few fixes, the window trusted the
// fixes two to eight times more, and the fused error grew by half.

#include <Eigen/Core>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

struct FixErrorModel {
  double echo_slope_xy = 0.0;         // s in (1), for x and y; in [0, 1)
  double echo_slope_yaw = 0.0;        // s_yaw, the same for yaw
  double covariance_inflation = 1.0;  // kappa tau in (3); >= 1 for correlated fixes

  // The factor (2)-(3) for the network's estimate `measured` (covariance `covariance`, floors
  // included) that started from `predicted`, all in the map frame.
  AbsoluteMeasurement factorFor(const Pose2& measured, const Eigen::Matrix3d& covariance,
                                const Pose2& predicted) const;
};

}  // namespace pidloc
