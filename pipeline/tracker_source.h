#pragma once
// TrackerSource: the PIDLoc tracker's fixes. At the first frame and then every
// localization.interval_m while it has lock (tracker_lock.h), the tracker refines the window's
// prediction against the tile cut around it (map_localizer.h); its estimate, with the covariance
// head's calibrated covariance, becomes an AbsolutePoseFactor (fix_error_model.h: the echo of the
// prediction taken out, the covariance inflated for the fixes' correlation), gated and robust in
// the window.
//
// With relocalization on, the source also keeps the lock's books (relocalization.h): a
// prediction beyond the tracker's capture range loses lock before the fix, lost_after_rejections
// fixes in a row that fail the gate lose it after, and such a streak whose fixes agree with each
// other re-anchors the window instead (the window forgets by their offset and takes the last).

#include <optional>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/pipeline/fusion_config.h"
#include "pidloc/pipeline/map_localizer.h"
#include "pidloc/pipeline/measurement_source.h"
#include "pidloc/pipeline/tracker_lock.h"

namespace pidloc {

class TrackerSource final : public MeasurementSource {
 public:
  // `tracker` needs a covariance head and the map the model's resolution, else DataError.
  // `lock` is shared with the search; `relocalization` says whether the lock can be lost.
  // The references must outlive the source.
  TrackerSource(const FusionConfig& config, const MapLocalizer& map, const PidlocLocalizer& tracker,
                const KeyframeSmoother& smoother, TrackerLock& lock, bool relocalization);

  SourceOutput measure(const SourceFrame& frame) override;
  void decided(const std::vector<UnaryDecision>& decisions, const WindowAfter& window) override;
  void record(FusionFrame* out) const override;

 private:
  // Whether the fix's measurement `fix` re-anchors the window (relocalization.h, "A window its
  // own fixes disprove"); when it does, what the window forgets into the frame.
  Matrix6d reanchor(const SourceFrame& frame, const UnaryMeasurement& fix);

  LocalizationConfig config_;
  RelocalizationConfig relocalization_config_;
  double gate_confidence_;
  const MapLocalizer& map_;
  const PidlocLocalizer& tracker_;
  const KeyframeSmoother& smoother_;
  TrackerLock& lock_;
  bool relocalization_;
  // This frame's.
  std::optional<FixAttempt> fix_;
  std::vector<LockEvent> events_;
  double milliseconds_ = 0.0;
};

}  // namespace pidloc
