#include "pidloc/pipeline/fix_error_model.h"

namespace pidloc {

AbsoluteMeasurement FixErrorModel::factorFor(const Pose2& measured,
                                             const Eigen::Matrix3d& covariance,
                                             const Pose2& predicted) const {
  const double gain_xy = 1.0 / (1.0 - echo_slope_xy), gain_yaw = 1.0 / (1.0 - echo_slope_yaw);
  AbsoluteMeasurement factor;
  factor.pose.x = predicted.x + gain_xy * (measured.x - predicted.x);
  factor.pose.y = predicted.y + gain_xy * (measured.y - predicted.y);
  factor.pose.yaw = wrapAngle(predicted.yaw + gain_yaw * wrapAngle(measured.yaw - predicted.yaw));
  const Eigen::Vector3d gain(gain_xy, gain_xy, gain_yaw);
  factor.covariance = covariance_inflation * gain.asDiagonal() * covariance * gain.asDiagonal();
  return factor;
}

}  // namespace pidloc
