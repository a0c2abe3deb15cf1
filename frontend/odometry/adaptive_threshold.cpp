#include "pidloc/frontend/odometry/adaptive_threshold.h"

#include <algorithm>
#include <cmath>

namespace pidloc::odometry {

// The initial threshold enters as one sample, as KISS-ICP does, so that a single small
// deviation on the second frame does not collapse sigma at once.
AdaptiveThreshold::AdaptiveThreshold(double initial_threshold, double min_motion, double max_range)
    : min_motion_(min_motion),
      max_range_(max_range),
      sum_squared_error_(initial_threshold * initial_threshold),
      samples_(1) {}

double AdaptiveThreshold::sigma() const {
  return std::sqrt(sum_squared_error_ / samples_);
}

double AdaptiveThreshold::modelError(const Pose3& deviation) const {
  const double cos_theta = std::clamp((deviation.linear().trace() - 1.0) / 2.0, -1.0, 1.0);
  const double theta = std::acos(cos_theta);
  return deviation.translation().norm() + 2.0 * max_range_ * std::sin(theta / 2.0);
}

void AdaptiveThreshold::update(const Pose3& deviation) {
  const double error = modelError(deviation);
  if (error <= min_motion_) return;
  sum_squared_error_ += error * error;
  ++samples_;
}

}  // namespace pidloc::odometry
