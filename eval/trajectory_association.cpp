#include "pidloc/eval/trajectory_association.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc::eval {

void matchTimestamps(const std::vector<double>& reference, const std::vector<double>& other,
                     double max_time_difference, std::vector<std::size_t>* reference_indices,
                     std::vector<std::size_t>* other_indices) {
  reference_indices->clear();
  other_indices->clear();
  if (other.empty()) return;
  // Both lists are sorted, so the nearest other stamp only moves forward: one linear sweep.
  // A tie keeps the earlier stamp, as numpy.argmin does in evo.
  std::size_t j = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    while (j + 1 < other.size() &&
           std::abs(other[j + 1] - reference[i]) < std::abs(other[j] - reference[i])) {
      ++j;
    }
    if (std::abs(other[j] - reference[i]) <= max_time_difference) {
      reference_indices->push_back(i);
      other_indices->push_back(j);
    }
  }
}

AssociatedPoses associateTrajectories(const Trajectory& ground_truth, const Trajectory& estimate,
                                      double max_time_difference) {
  if (ground_truth.empty()) throw std::invalid_argument("the ground-truth trajectory is empty");
  if (estimate.empty()) throw std::invalid_argument("the estimated trajectory is empty");

  AssociatedPoses pairs;
  if (!ground_truth.hasStamps() || !estimate.hasStamps()) {
    if (ground_truth.size() != estimate.size()) {
      throw std::invalid_argument("trajectories of different lengths: the ground truth has " +
                                  std::to_string(ground_truth.size()) + " poses, the estimate " +
                                  std::to_string(estimate.size()) +
                                  " (without timestamps on both sides poses are paired by index)");
    }
    pairs.ground_truth = ground_truth.poses;
    pairs.estimate = estimate.poses;
    return pairs;
  }

  // As evo: the shorter trajectory is the reference, so that each of its poses finds a partner.
  const bool ground_truth_is_reference = ground_truth.size() <= estimate.size();
  const Trajectory& reference = ground_truth_is_reference ? ground_truth : estimate;
  const Trajectory& other = ground_truth_is_reference ? estimate : ground_truth;
  std::vector<std::size_t> reference_indices, other_indices;
  matchTimestamps(reference.stamps, other.stamps, max_time_difference, &reference_indices,
                  &other_indices);
  if (reference_indices.empty()) {
    throw std::invalid_argument("no timestamps of the estimate (" +
                                std::to_string(estimate.stamps.front()) + " ... " +
                                std::to_string(estimate.stamps.back()) + " s) lie within " +
                                std::to_string(max_time_difference) + " s of the ground truth's (" +
                                std::to_string(ground_truth.stamps.front()) + " ... " +
                                std::to_string(ground_truth.stamps.back()) + " s)");
  }

  pairs.by_timestamp = true;
  for (std::size_t k = 0; k < reference_indices.size(); ++k) {
    const std::size_t gt = ground_truth_is_reference ? reference_indices[k] : other_indices[k];
    const std::size_t est = ground_truth_is_reference ? other_indices[k] : reference_indices[k];
    pairs.ground_truth.push_back(ground_truth.poses[gt]);
    pairs.estimate.push_back(estimate.poses[est]);
    pairs.stamps.push_back(ground_truth.stamps[gt]);
  }
  return pairs;
}

}  // namespace pidloc::eval
