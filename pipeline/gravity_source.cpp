#include "pidloc/pipeline/gravity_source.h"

#include <fmt/format.h>

#include <cmath>

#include "pidloc/io/data_error.h"

namespace pidloc {

void requireOxtsPerScan(const Sequence& sequence, const char* why) {
  if (!sequence.oxts() || sequence.oxts()->size() < sequence.size()) {
    throw DataError(sequence.path().string() + "/oxts", "",
                    fmt::format("one OXTS packet per scan for the accelerometers ({})", why),
                    fmt::format("{} packets for {} scans",
                                sequence.oxts() ? sequence.oxts()->size() : 0, sequence.size()));
  }
}

GravitySource::GravitySource(const GravityConfig& config, const Sequence& sequence,
                             const KeyframeSmoother& smoother)
    : config_(config), sequence_(sequence), smoother_(smoother), estimator_(config) {
  requireOxtsPerScan(sequence, "or gravity.enabled: false");
}

SourceOutput GravitySource::measure(const SourceFrame& frame) {
  decision_ = GateDecision::kNone;
  reading_ = estimator_.addFrame(frame.time, specificForceOf((*sequence_.oxts())[frame.index]),
                                 frame.motion, frame.odometry_tracked);
  SourceOutput out;
  if (reading_ && reading_->accepted) {
    out.measurements.push_back(smoother_.gravity(
        Key(frame.index), GravityMeasurement{reading_->up, config_.sigma_deg * M_PI / 180.0}));
  }
  return out;
}

void GravitySource::decided(const std::vector<UnaryDecision>& decisions, const WindowAfter&) {
  if (!decisions.empty()) decision_ = decisions.front().decision;
}

void GravitySource::record(FusionFrame* out) const {
  out->gravity = reading_;
  out->gravity_decision = decision_;
}

}  // namespace pidloc
