#pragma once
// Absolute and relative pose errors of an estimate against its ground truth, paired pose by pose
// (see trajectory_association.h), with evo's definitions:
//   APE_i = |t(gt_i) - t(S est_i)|, S the alignment (evo_ape's default "translation part");
//   RPE over `delta` frames: E = (gt_i^-1 gt_j)^-1 (est_i^-1 est_j), j = i + delta;
//   translation error |t(E)| in metres, rotation error angle(R(E)) in degrees.

#include <cstddef>
#include <vector>

#include "pidloc/eval/error_statistics.h"
#include "pidloc/eval/trajectory_alignment.h"

namespace pidloc::eval {

// Per-pose translation error of the (already aligned) estimate. Throws std::invalid_argument
// when the lists differ in length (naming both) or are empty.
std::vector<double> absoluteTranslationErrors(const std::vector<Pose3>& ground_truth,
                                              const std::vector<Pose3>& estimate);

struct AbsolutePoseError {
  Similarity3 alignment;  // applied to the estimate before measuring
  std::vector<Pose3> aligned_estimate;
  std::vector<double> errors;  // metres, one per pose
  ErrorStatistics translation_m;
};
AbsolutePoseError absolutePoseError(const std::vector<Pose3>& ground_truth,
                                    const std::vector<Pose3>& estimate, Alignment alignment);

struct RelativePoseErrorOptions {
  std::size_t delta = 1;  // frames between the two poses of a pair; must be at least 1
  // false (evo's default): pairs (0, d), (d, 2d), ... that do not overlap;
  // true: every pair (i, i + d), as in Sturm et al.'s TUM benchmark tool.
  bool all_pairs = false;
};

struct RelativePoseError {
  std::vector<double> translation_errors_m;
  std::vector<double> rotation_errors_deg;
  ErrorStatistics translation_m;  // count 0 when the trajectory is shorter than delta + 1
  ErrorStatistics rotation_deg;
  bool empty() const { return translation_errors_m.empty(); }
};
RelativePoseError relativePoseError(const std::vector<Pose3>& ground_truth,
                                    const std::vector<Pose3>& estimate,
                                    const RelativePoseErrorOptions& options = {});

// Rotation angle in [0, pi] of R (never NaN, accurate near 0).
double rotationAngle(const Eigen::Matrix3d& rotation);

// Distance travelled along the poses up to each one: 0, |p1 - p0|, ... (the KITTI devkit's
// trajectoryDistances, and the x axis of error-over-distance plots).
std::vector<double> travelledDistances(const std::vector<Pose3>& poses);

// Throws std::invalid_argument unless both lists are non-empty and of equal length.
void requireSamePoseCount(const std::vector<Pose3>& ground_truth,
                          const std::vector<Pose3>& estimate);

}  // namespace pidloc::eval
