#include "pidloc/pipeline/tracker_source.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pidloc/io/data_error.h"
#include "pidloc/pipeline/stopwatch.h"

namespace pidloc {
namespace {
constexpr double kDegree = M_PI / 180.0;

// What a fix told the window, as an offset from the prediction it started at.
FixOffset offsetFromPrediction(const FixAttempt& fix) {
  if (!fix.factor) return {};
  return {planarError(fix.factor->pose, fix.predicted), fix.factor->covariance};
}
}  // namespace

TrackerSource::TrackerSource(const FusionConfig& config, const MapLocalizer& map,
                             const PidlocLocalizer& tracker, const KeyframeSmoother& smoother,
                             TrackerLock& lock, bool relocalization)
    : config_(config.localization),
      relocalization_config_(config.relocalization),
      gate_confidence_(config.smoother.gate_confidence),
      map_(map),
      tracker_(tracker),
      smoother_(smoother),
      lock_(lock),
      relocalization_(relocalization) {
  const PidlocDataConfig& data = tracker.config().data;
  const SatelliteMap& m = map.map();
  if (std::abs(m.metresPerPixel() / data.tile_metres_per_pixel - 1.0) > 0.01) {
    throw DataError(m.path().string(), "resolution",
                    fmt::format("{:.5f} m per pixel, the model's data.tile_metres_per_pixel",
                                data.tile_metres_per_pixel),
                    fmt::format("{:.5f}", m.metresPerPixel()));
  }
  if (!tracker.hasCovariance()) {
    throw DataError(config.localization.model, "",
                    "a PIDLoc model with a covariance head (network.covariance_head: diagonal)",
                    "a model without one");
  }
}

SourceOutput TrackerSource::measure(const SourceFrame& frame) {
  fix_.reset();
  events_.clear();
  milliseconds_ = 0.0;
  SourceOutput out;
  if (lock_.lost() || !lock_.due(frame.index, frame.travelled_m)) return out;
  const Stopwatch stopwatch;
  if (relocalization_) {
    if (auto why = lock_.monitor().beforeFix(frame.predicted_covariance)) {
      events_.push_back({LockEvent::Kind::kLost, std::move(*why)});
      milliseconds_ = stopwatch.milliseconds();
      return out;  // the search has this frame's turn
    }
  }
  fix_ = map_.refine(frame.index, frame.scan, toPose2(frame.predicted), tracker_, &out.gap,
                     &out.warning);
  if (fix_->measured) {
    fix_->factor = config_.fix_errors.factorFor(*fix_->measured, fix_->covariance, fix_->predicted);
    UnaryMeasurement measurement = smoother_.absolute(Key(frame.index), *fix_->factor);
    if (relocalization_) out.forget = reanchor(frame, measurement);
    out.measurements.push_back(std::move(measurement));
  }
  milliseconds_ = stopwatch.milliseconds();
  return out;
}

Matrix6d TrackerSource::reanchor(const SourceFrame& frame, const UnaryMeasurement& fix) {
  // Without a gate no fix fails it, and none can disprove the window.
  if (gate_confidence_ <= 0.0) return Matrix6d::Zero();
  // The fix's own gate test, asked ahead of the window against the last pose's covariance
  // without this frame's odometry noise: a little stricter than the window's.
  const bool fails_gate =
      !fix.innovation(frame.predicted, frame.predicted_covariance).accepts(gate_confidence_);
  const FixOffset offset = offsetFromPrediction(*fix_);
  std::optional<std::string> why = lock_.monitor().reanchors(offset, fails_gate, gate_confidence_);
  if (!why) return Matrix6d::Zero();
  // Forgetting by the offset (at least the tracker's trained range) lets the fix pass the gate
  // and place the window; the keyframes before this one stay where they were.
  const RelocalizationConfig& c = relocalization_config_;
  const double xy =
      std::max(offset.offset.head<2>().squaredNorm(), std::pow(2.0 * c.capture_sigma_xy_m, 2));
  const double yaw = std::max(offset.offset(2) * offset.offset(2),
                              std::pow(2.0 * c.capture_sigma_yaw_deg * kDegree, 2));
  Matrix6d forget = Matrix6d::Zero();
  forget.diagonal() << xy, xy, 0.0, 0.0, 0.0, yaw;
  events_.push_back({LockEvent::Kind::kReanchored, std::move(*why)});
  return forget;
}

void TrackerSource::decided(const std::vector<UnaryDecision>& decisions, const WindowAfter&) {
  if (!fix_) return;
  if (!decisions.empty()) {
    fix_->decision = decisions.front().decision;
    fix_->mahalanobis_squared = decisions.front().mahalanobis_squared;
  }
  const bool gated =
      fix_->decision == GateDecision::kAccepted || fix_->decision == GateDecision::kRejectedByGate;
  if (relocalization_ && gated) {
    if (auto why = lock_.monitor().afterFix(fix_->decision == GateDecision::kAccepted,
                                            offsetFromPrediction(*fix_))) {
      events_.push_back({LockEvent::Kind::kLost, std::move(*why)});
    }
  }
}

void TrackerSource::record(FusionFrame* out) const {
  if (fix_) out->fix = fix_;
  out->lock_events.insert(out->lock_events.end(), events_.begin(), events_.end());
  out->pidloc_ms += milliseconds_;
}

}  // namespace pidloc
