#include "pidloc/frontend/odometry/deskew.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "pidloc/geometry/lie.h"

namespace pidloc::odometry {

std::vector<double> azimuthTimestamps(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> times(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double yaw = -std::atan2(points[i].y(), points[i].x());
    times[i] = 0.5 * (yaw / M_PI + 1.0);
  }
  return times;
}

void deskew(std::vector<Eigen::Vector3d>* points, const std::vector<double>& timestamps,
            const Pose3& sweep_motion) {
  if (timestamps.size() != points->size()) return;
  constexpr int kBins = 1024;
  const Vector6d xi = logSE3(sweep_motion);
  if (xi.norm() < 1e-9) return;
  struct Motion {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
  };
  std::vector<Motion> table(kBins + 1);
  for (int b = 0; b <= kBins; ++b) {
    const Pose3 motion = expSE3((static_cast<double>(b) / kBins - 0.5) * xi);
    table[b] = {motion.linear(), motion.translation()};
  }
  for (std::size_t i = 0; i < points->size(); ++i) {
    const double s = std::clamp(timestamps[i], 0.0, 1.0);
    const Motion& m = table[static_cast<int>(std::lround(s * kBins))];
    (*points)[i] = m.rotation * (*points)[i] + m.translation;
  }
}

}  // namespace pidloc::odometry
