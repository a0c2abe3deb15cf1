#pragma once
// TrackerLock: the state the tracker source and the relocalization search share, as one object.
// The loss-of-lock state machine (LockMonitor, relocalization.h) says which of the two runs:
// the tracker while it has lock, the search while it has not. One schedule says when: PIDLoc runs
// at the first frame and then whenever the distance travelled since its last run, the tracker's
// or a search's, reaches localization.interval_m with lock or relocalization.search_interval_m
// without. A tracker that finds its prediction beyond its capture range at a due frame loses lock
// there, and the search takes that frame's turn.

#include <cstddef>
#include <optional>

#include "pidloc/pipeline/relocalization.h"

namespace pidloc {

class TrackerLock {
 public:
  TrackerLock(double fix_interval_m, const RelocalizationConfig& config)
      : monitor_(config),
        fix_interval_m_(fix_interval_m),
        search_interval_m_(config.search_interval_m) {}

  LockMonitor& monitor() { return monitor_; }
  const LockMonitor& monitor() const { return monitor_; }
  bool lost() const { return monitor_.lost(); }

  // Whether PIDLoc is due at frame `index`, `travelled_m` after the frame before. The first call
  // in a frame counts the distance and decides, with the lock as it was when the frame began;
  // later calls in the same frame get the same answer. Whichever of the two sources has the
  // lock's turn asks every frame.
  bool due(std::size_t index, double travelled_m) {
    if (frame_ == index) return due_;
    frame_ = index;
    travelled_m_ += travelled_m;
    due_ = index == 0 || travelled_m_ >= (lost() ? search_interval_m_ : fix_interval_m_);
    if (due_) travelled_m_ = 0.0;
    return due_;
  }

 private:
  LockMonitor monitor_;
  double fix_interval_m_;
  double search_interval_m_;
  double travelled_m_ = 0.0;  // since PIDLoc last ran
  std::optional<std::size_t> frame_;
  bool due_ = false;
};

}  // namespace pidloc
