#pragma once
// SearchSource: relocalization while the tracker has no lock (relocalization.h). Every
// relocalization.search_interval_m the wide single-frame model searches from the window's
// prediction (one or more probes along the heading, each refined `passes` times); a search that
// is not a look-alike enters the window as a wide fix. Every search since the loss is also
// weighed in the hypothesis grid (hypothesis_grid.h); when the grid is sure and the window's
// prediction fails its gate against the grid, the window forgets its past at that frame and
// takes the grid's estimate instead. Lock is found again once enough searches in a row passed
// the gate and confirmed the prediction.

#include <optional>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/pipeline/hypothesis_grid.h"
#include "pidloc/pipeline/map_localizer.h"
#include "pidloc/pipeline/measurement_source.h"
#include "pidloc/pipeline/tracker_lock.h"

namespace pidloc {

class SearchSource final : public MeasurementSource {
 public:
  // `wide` must take the tiles `tracker` takes (size and resolution), else DataError. The
  // references must outlive the source; `lock` is shared with the tracker.
  SearchSource(const RelocalizationConfig& config, const MapLocalizer& map,
               const PidlocLocalizer& wide, const PidlocLocalizer& tracker,
               const KeyframeSmoother& smoother, TrackerLock& lock);

  SourceOutput measure(const SourceFrame& frame) override;
  void decided(const std::vector<UnaryDecision>& decisions, const WindowAfter& window) override;
  void record(FusionFrame* out) const override;

 private:
  SearchAttempt search(const SourceFrame& frame, GapKind* gap, std::string* warning) const;
  // Weighs the found search in the grid and says whether the grid overrules the window; when
  // it does, `out` gets the grid's estimate and the window's forgetting.
  void weighInGrid(const SourceFrame& frame, SourceOutput* out);

  RelocalizationConfig config_;
  const MapLocalizer& map_;
  const PidlocLocalizer& wide_;
  const KeyframeSmoother& smoother_;
  TrackerLock& lock_;
  std::optional<HypothesisGrid> grid_;  // while lost, from the first search
  // This frame's.
  std::optional<SearchAttempt> search_;
  std::vector<LockEvent> events_;
  double milliseconds_ = 0.0;
};

}  // namespace pidloc
