#pragma once
// A multi-start search for the wide (first) model of a single-frame estimate.
//
// Why: a model trained on starts up to +-20 m captures the truth from most of them, but from the
// farthest it stops in a look-alike or barely moves (on unseen areas a quarter of the frames
// end 10 m or more off, and they carry three quarters of the mean error). Some of a ring of
// starts around the given one are nearer the truth than it. Estimates that reach the truth from
// different starts end together; estimates that fail end where their own start led them, apart
// from each other. So the estimate most others agree with is taken, and nothing but the
// estimates decides (no truth, no score the model was not trained for).
//
// Starts: the given start and `ring_starts` more on each circle of radii_m around it, evenly
// spaced in angle from straight ahead (the start's own heading), all with the start's yaw.
// Agreement: two estimates agree when their positions are within agree_m. The chosen estimate
// is the one with the most agreeing estimates (itself included); ties go to the earlier start,
// so with no agreement at all the given start's own estimate stands.
//
// Verification (candidates > 1): votes alone cannot tell the truth's basin from a look-alike's
// when both gather as many estimates (calib: in 76 of the 136 frames whose choice ends 10 m or
// more off, the truth is the second or third most agreed place). So the `candidates` most
// agreed places, each more than distinct_m from every one before it, go on to the next stage of
// the cascade (the tracker), and each is scored by its votes and that stage's covariance there:
//   score = agreeing - covariance_weight * log det(Sigma_xy),
// the highest wins (ties: the earlier, the more agreed). Why the covariance: the tracker's head was
// trained to predict its own error, and at a look-alike it is unsure (calib: median log det -2.5
// where it ends within 1 m of the truth, +2.6 where it ends 10 m or more off). Why not the
// covariance alone: a lone estimate the tracker happens to be sure of would beat a well-gathered
// truth (calib, four candidates: mean error 3.04 m by the covariance alone, 3.41 by the votes
// alone, 2.24 by the score with weight 2, weights 1-4 within 0.2 m of it, by
// tools/verify_candidates.py; on a held-out split 2.76 m against 4.40 by the votes alone).
// Without a covariance the votes decide alone.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc {

struct StartSearch {
  std::vector<double> radii_m;     // circles of starts around the given one; none: no search
  int ring_starts = 8;             // starts on each circle
  double agree_m = 1.0;            // estimates whose positions are this close agree
  int candidates = 1;              // places handed to the next stage; 1: the most agreed alone
  double distinct_m = 2.0;         // candidates are farther apart than this
  double covariance_weight = 2.0;  // of log det(Sigma_xy) against one vote (chosen on calib)

  bool enabled() const { return !radii_m.empty(); }
};

// The starts of a search around `start` (map frame), the given start first.
std::vector<Pose2> searchStarts(const StartSearch& search, const Pose2& start);

struct SearchChoice {
  std::size_t index = 0;  // into the estimates
  int agreeing = 1;       // estimates within agree_m of it, itself included
};
// The estimate that the most others agree with (see above). Throws on an empty list.
SearchChoice mostAgreedEstimate(const std::vector<Pose2>& estimates, double agree_m);
// At most `count` estimates, most agreed first (ties: the earlier), each farther than distinct_m
// from every one before it; the first is mostAgreedEstimate's. Throws on an empty list.
std::vector<SearchChoice> distinctCandidates(const std::vector<Pose2>& estimates, double agree_m,
                                             double distinct_m, int count);

// A candidate place after the next stage ran from it.
struct SearchCandidate {
  SearchChoice choice;                        // which estimate of the search, with its votes
  Pose2 refined;                              // the next stage's estimate from it
  std::optional<Eigen::Matrix3d> covariance;  // the next stage's, map frame
};
// The index of the candidate to go on with (the highest score above). Throws on an empty list.
std::size_t verifiedCandidate(const std::vector<SearchCandidate>& candidates,
                              double covariance_weight);

// Fails with std::invalid_argument naming the key when a value is out of range.
void validate(const StartSearch& search);

}  // namespace pidloc
