#pragma once
// Pairing the poses of an estimate with those of the ground truth before any metric:
//   both trajectories carry timestamps (TUM): each pose of the shorter one is paired with the
//     pose of the longer one nearest in time, kept when |dt| <= max_time_difference (evo's
//     associate_trajectories, default 0.01 s);
//   otherwise (KITTI, or one side without stamps): pose i with pose i, and the two must have the
//     same length.

#include <cstddef>
#include <vector>

#include "pidloc/io/trajectory.h"

namespace pidloc::eval {

struct AssociatedPoses {
  std::vector<Pose3> ground_truth;
  std::vector<Pose3> estimate;  // estimate[i] belongs with ground_truth[i]
  std::vector<double> stamps;   // ground-truth time of each pair; empty when paired by index
  bool by_timestamp = false;
};

// Throws std::invalid_argument for an empty trajectory, for index pairing of trajectories of
// different lengths (naming both), and when no pair of stamps lies within the tolerance.
AssociatedPoses associateTrajectories(const Trajectory& ground_truth, const Trajectory& estimate,
                                      double max_time_difference = 0.01);

// The indices, into `reference` and `other`, of the pairs that evo's matching_time_indices
// would form: for each reference stamp, the nearest other stamp within the tolerance. Both
// lists must be sorted (the readers guarantee it).
void matchTimestamps(const std::vector<double>& reference, const std::vector<double>& other,
                     double max_time_difference, std::vector<std::size_t>* reference_indices,
                     std::vector<std::size_t>* other_indices);

}  // namespace pidloc::eval
