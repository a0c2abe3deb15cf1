#include "pidloc/eval/trajectory_metrics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc::eval {

void requireSamePoseCount(const std::vector<Pose3>& ground_truth,
                          const std::vector<Pose3>& estimate) {
  if (ground_truth.empty()) throw std::invalid_argument("the ground-truth trajectory is empty");
  if (estimate.empty()) throw std::invalid_argument("the estimated trajectory is empty");
  if (ground_truth.size() != estimate.size()) {
    throw std::invalid_argument("trajectories of different lengths: the ground truth has " +
                                std::to_string(ground_truth.size()) + " poses, the estimate " +
                                std::to_string(estimate.size()));
  }
}

std::vector<double> absoluteTranslationErrors(const std::vector<Pose3>& ground_truth,
                                              const std::vector<Pose3>& estimate) {
  requireSamePoseCount(ground_truth, estimate);
  std::vector<double> errors;
  errors.reserve(ground_truth.size());
  for (std::size_t i = 0; i < ground_truth.size(); ++i) {
    errors.push_back((ground_truth[i].translation() - estimate[i].translation()).norm());
  }
  return errors;
}

AbsolutePoseError absolutePoseError(const std::vector<Pose3>& ground_truth,
                                    const std::vector<Pose3>& estimate, Alignment alignment) {
  requireSamePoseCount(ground_truth, estimate);
  AbsolutePoseError ape;
  ape.alignment = alignTrajectory(estimate, ground_truth, alignment);
  ape.aligned_estimate = ape.alignment.apply(estimate);
  ape.errors = absoluteTranslationErrors(ground_truth, ape.aligned_estimate);
  ape.translation_m = summarizeErrors(ape.errors);
  return ape;
}

double rotationAngle(const Eigen::Matrix3d& rotation) {
  // atan2(sin, cos) rather than the devkit's acos(cos): the same angle, but acos loses half the
  // digits near 0 (1e-8 rad of noise on a perfect estimate), exactly where good methods are.
  const double cosine = 0.5 * (rotation.trace() - 1.0);
  const Eigen::Vector3d axis(rotation(2, 1) - rotation(1, 2), rotation(0, 2) - rotation(2, 0),
                             rotation(1, 0) - rotation(0, 1));
  return std::atan2(0.5 * axis.norm(), cosine);
}

RelativePoseError relativePoseError(const std::vector<Pose3>& ground_truth,
                                    const std::vector<Pose3>& estimate,
                                    const RelativePoseErrorOptions& options) {
  requireSamePoseCount(ground_truth, estimate);
  if (options.delta == 0) throw std::invalid_argument("the RPE delta must be at least 1 frame");
  constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

  RelativePoseError rpe;
  const std::size_t step = options.all_pairs ? 1 : options.delta;
  for (std::size_t i = 0; i + options.delta < ground_truth.size(); i += step) {
    const std::size_t j = i + options.delta;
    const Pose3 gt_motion = ground_truth[i].inverse() * ground_truth[j];
    const Pose3 est_motion = estimate[i].inverse() * estimate[j];
    const Pose3 error = gt_motion.inverse() * est_motion;
    rpe.translation_errors_m.push_back(error.translation().norm());
    rpe.rotation_errors_deg.push_back(rotationAngle(error.linear()) * kDegreesPerRadian);
  }
  if (!rpe.empty()) {
    rpe.translation_m = summarizeErrors(rpe.translation_errors_m);
    rpe.rotation_deg = summarizeErrors(rpe.rotation_errors_deg);
  }
  return rpe;
}

std::vector<double> travelledDistances(const std::vector<Pose3>& poses) {
  std::vector<double> distances;
  distances.reserve(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    distances.push_back(i == 0 ? 0.0
                               : distances.back() +
                                     (poses[i].translation() - poses[i - 1].translation()).norm());
  }
  return distances;
}

}  // namespace pidloc::eval
