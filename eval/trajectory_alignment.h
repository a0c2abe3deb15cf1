#pragma once
// Aligning an estimated trajectory to the ground truth before measuring absolute errors, as evo
// does (Umeyama, "Least-squares estimation of transformation parameters between two point
// patterns", PAMI 1991): only the positions take part; the transform found is then applied to
// whole poses.
//   none: identity (the estimate is already in the ground-truth frame)
//   se3:  rotation + translation (odometry, whose frame is arbitrary)
//   sim3: rotation + translation + scale (monocular methods, whose scale is unobservable)

#include <optional>
#include <string_view>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc::eval {

enum class Alignment { kNone, kSe3, kSim3 };

std::string_view alignmentName(Alignment alignment);  // "none", "se3", "sim3"
std::optional<Alignment> parseAlignment(std::string_view name);

// x -> scale * R x + t. Applied to a pose it moves and scales the position and rotates the
// orientation; the scale never touches a rotation.
struct Similarity3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d apply(const Eigen::Vector3d& point) const;
  Pose3 apply(const Pose3& pose) const;
  std::vector<Pose3> apply(const std::vector<Pose3>& poses) const;
};

// The similarity that minimises sum |target_i - (s R source_i + t)|^2; the scale is fixed to 1
// unless `estimate_scale`. Throws std::invalid_argument when the point sets differ in size, are
// empty, or (with scale) when the source points all coincide, since no scale fits a single point.
Similarity3 umeyamaAlignment(const std::vector<Eigen::Vector3d>& source,
                             const std::vector<Eigen::Vector3d>& target, bool estimate_scale);

// The transform that takes `estimate` onto `ground_truth` (paired pose by pose).
Similarity3 alignTrajectory(const std::vector<Pose3>& estimate,
                            const std::vector<Pose3>& ground_truth, Alignment alignment);

std::vector<Eigen::Vector3d> positionsOf(const std::vector<Pose3>& poses);

}  // namespace pidloc::eval
