#include "pidloc/backend/keyframe_selector.h"

#include <cmath>
#include <stdexcept>

namespace pidloc {

KeyframeSelector::KeyframeSelector(double distance_m, double angle_deg)
    : distance_m_(distance_m), angle_rad_(angle_deg * M_PI / 180.0) {
  if (!(std::isfinite(distance_m) && distance_m >= 0.0)) {
    throw std::invalid_argument("KeyframeSelector: keyframe_distance_m must be finite and >= 0");
  }
  if (!(std::isfinite(angle_deg) && angle_deg >= 0.0)) {
    throw std::invalid_argument("KeyframeSelector: keyframe_angle_deg must be finite and >= 0");
  }
}

PoseWithCovariance KeyframeSelector::extended(const Pose3& odometry,
                                              const Matrix6d& covariance) const {
  return compose(since_keyframe_, {odometry, covariance});
}

bool KeyframeSelector::farEnough(const PoseWithCovariance& since_keyframe) const {
  return since_keyframe.pose.translation().norm() >= distance_m_ ||
         logSO3(since_keyframe.pose.linear()).norm() >= angle_rad_;
}

void KeyframeSelector::commit(const PoseWithCovariance& since_keyframe, bool keyframe) {
  since_keyframe_ = keyframe ? PoseWithCovariance{} : since_keyframe;
}

}  // namespace pidloc
