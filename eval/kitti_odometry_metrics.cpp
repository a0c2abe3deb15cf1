#include "pidloc/eval/kitti_odometry_metrics.h"

#include "pidloc/eval/trajectory_metrics.h"

namespace pidloc::eval {

std::optional<std::size_t> lastFrameFromSegmentLength(const std::vector<double>& distances,
                                                      std::size_t first_frame, double length) {
  for (std::size_t i = first_frame; i < distances.size(); ++i) {
    if (distances[i] > distances[first_frame] + length) return i;
  }
  return std::nullopt;
}

KittiOdometryErrors kittiOdometryErrors(const std::vector<Pose3>& ground_truth,
                                        const std::vector<Pose3>& estimate) {
  requireSamePoseCount(ground_truth, estimate);
  const std::vector<double> distances = travelledDistances(ground_truth);

  KittiOdometryErrors result;
  for (std::size_t first = 0; first < ground_truth.size(); first += kKittiStepSize) {
    for (double length : kittiSegmentLengths()) {
      const std::optional<std::size_t> last = lastFrameFromSegmentLength(distances, first, length);
      if (!last) continue;
      const Pose3 gt_delta = ground_truth[first].inverse() * ground_truth[*last];
      const Pose3 est_delta = estimate[first].inverse() * estimate[*last];
      const Pose3 error = est_delta.inverse() * gt_delta;
      KittiSegmentError segment;
      segment.first_frame = first;
      segment.length_m = length;
      segment.rotation_error_rad_per_m = rotationAngle(error.linear()) / length;
      segment.translation_error_m_per_m = error.translation().norm() / length;
      segment.speed_m_per_s = length / (0.1 * static_cast<double>(*last - first + 1));
      result.segments.push_back(segment);
    }
  }
  if (result.segments.empty()) return result;

  double t_sum = 0.0, r_sum = 0.0;
  for (const KittiSegmentError& segment : result.segments) {
    t_sum += segment.translation_error_m_per_m;
    r_sum += segment.rotation_error_rad_per_m;
  }
  const double n = static_cast<double>(result.segments.size());
  constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
  result.translation_error_pct = 100.0 * t_sum / n;
  // rad/m -> deg/m -> deg per 100 m.
  result.rotation_error_deg_per_100m = 100.0 * kDegreesPerRadian * r_sum / n;
  return result;
}

}  // namespace pidloc::eval
