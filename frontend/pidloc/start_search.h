#pragma once
// A multi-start search for the wide (first) model of a single-frame estimate.
//
// Why: a model trained on starts up to +-20 m captures the truth from most of them, but from the
// farthest it stops in a look-alike or barely moves (2026-12-17: a quarter of the test2 frames
// end 10 m or more off, and they carry three quarters of the mean error). Some of a ring of starts
// around the given one are nearer the truth than it. Estimates that reach the truth from
// different starts end together; estimates that fail end where their own start led them, apart
// from each other. So the estimate most others agree with is taken, and nothing but the
// estimates decides (no truth, no score the model was not trained for).
//
// Starts: the given start and `ring_starts` more on each circle of radii_m around it, evenly
// spaced in angle from straight ahead (the start's own heading), all with the start's yaw.
// Agreement: two estimates agree when their positions are within agree_m. The chosen estimate
// is the one with the most agreeing estimates (itself included); ties go to the earlier start,
// so with no agreement at all the given start's own estimate stands.

#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc {

struct StartSearch {
  std::vector<double> radii_m;  // circles of starts around the given one; none: no search
  int ring_starts = 8;          // starts on each circle
  double agree_m = 1.0;         // estimates whose positions are this close agree

  bool enabled() const { return !radii_m.empty(); }
  std::size_t size() const { return 1 + radii_m.size() * std::size_t(ring_starts); }
};

// The starts of a search around `start` (map frame), the given start first.
std::vector<Pose2> searchStarts(const StartSearch& search, const Pose2& start);

struct SearchChoice {
  std::size_t index = 0;  // into the estimates
  int agreeing = 1;       // estimates within agree_m of it, itself included
};
// The estimate that the most others agree with (see above). Throws on an empty list.
SearchChoice mostAgreedEstimate(const std::vector<Pose2>& estimates, double agree_m);

// Fails with std::invalid_argument naming the key when a value is out of range.
void validate(const StartSearch& search);

}  // namespace pidloc
