#pragma once
// GravitySource: roll and pitch from the accelerometers. Every gravity.window_s a
// GravityEstimator reading (the OXTS packets' specific force fitted to the odometry's positions,
// which takes the vehicle's own acceleration out) enters the window as a GravityFactor.

#include <optional>
#include <vector>

#include "pidloc/io/sequence.h"
#include "pidloc/pipeline/gravity_estimator.h"
#include "pidloc/pipeline/measurement_source.h"

namespace pidloc {

class GravitySource final : public MeasurementSource {
 public:
  // `sequence` needs one OXTS packet per scan, else DataError. The references must outlive the
  // source.
  GravitySource(const GravityConfig& config, const Sequence& sequence,
                const KeyframeSmoother& smoother);

  SourceOutput measure(const SourceFrame& frame) override;
  void decided(const std::vector<UnaryDecision>& decisions, const WindowAfter& window) override;
  void record(FusionFrame* out) const override;

 private:
  GravityConfig config_;
  const Sequence& sequence_;
  const KeyframeSmoother& smoother_;
  GravityEstimator estimator_;
  // This frame's.
  std::optional<GravityReading> reading_;
  GateDecision decision_ = GateDecision::kNone;
};

// Throws DataError unless `sequence` has one OXTS packet per scan; `why` names what needs them.
void requireOxtsPerScan(const Sequence& sequence, const char* why);

}  // namespace pidloc
