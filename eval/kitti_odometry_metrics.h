#pragma once
// The KITTI odometry benchmark's segment errors, as the devkit's evaluate_odometry.cpp computes
// them (Geiger et al., CVPR 2012):
//   - distances along the ground truth (travelledDistances, the devkit's trajectoryDistances);
//   - for every 10th first frame (step_size 10) and each length 100, 200, ..., 800 m, the last
//     frame is the first whose distance exceeds the first frame's by more than the length
//     (lastFrameFromSegmentLength); segments that run past the end are skipped;
//   - error = (est_f^-1 est_l)^-1 (gt_f^-1 gt_l); r_err = angle(error) / length (rad/m),
//     t_err = |t(error)| / length (m/m);
//   - the sequence figures are the means over all segments.
// Differences from the devkit: double instead of float arithmetic, the angle from atan2 instead
// of acos (same value, no precision loss near zero), and the means are returned in the units
// papers quote (t_err in %, r_err in deg per 100 m) instead of m/m and rad/m.

#include <cstddef>
#include <optional>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc::eval {

struct KittiSegmentError {
  std::size_t first_frame = 0;
  double length_m = 0.0;
  double rotation_error_rad_per_m = 0.0;
  double translation_error_m_per_m = 0.0;
  double speed_m_per_s = 0.0;  // length / (0.1 s * frames), the devkit's 10 Hz assumption
};

struct KittiOdometryErrors {
  std::vector<KittiSegmentError> segments;
  // Means over all segments; nullopt when the trajectory is too short for a 100 m segment.
  std::optional<double> translation_error_pct;
  std::optional<double> rotation_error_deg_per_100m;
};

// The devkit's constants.
inline constexpr std::size_t kKittiStepSize = 10;
inline const std::vector<double>& kittiSegmentLengths() {
  static const std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  return lengths;
}

// First index i >= first_frame with distances[i] > distances[first_frame] + length, or nullopt.
std::optional<std::size_t> lastFrameFromSegmentLength(const std::vector<double>& distances,
                                                      std::size_t first_frame, double length);

// Throws std::invalid_argument when the trajectories differ in length or are empty.
KittiOdometryErrors kittiOdometryErrors(const std::vector<Pose3>& ground_truth,
                                        const std::vector<Pose3>& estimate);

}  // namespace pidloc::eval
