#include "pidloc/pipeline/search_source.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "pidloc/factors/chi_square.h"
#include "pidloc/io/data_error.h"
#include "pidloc/pipeline/stopwatch.h"

namespace pidloc {

SearchSource::SearchSource(const RelocalizationConfig& config, const MapLocalizer& map,
                           const PidlocLocalizer& wide, const PidlocLocalizer& tracker,
                           const KeyframeSmoother& smoother, TrackerLock& lock)
    : config_(config), map_(map), wide_(wide), smoother_(smoother), lock_(lock) {
  const PidlocDataConfig& data = tracker.config().data;
  const PidlocDataConfig& w = wide.config().data;
  if (w.tile_size != data.tile_size ||
      std::abs(w.tile_metres_per_pixel / data.tile_metres_per_pixel - 1.0) > 0.01) {
    throw DataError(
        config.model, "data",
        fmt::format("the tracker's tiles ({} px at {:.5f} m per pixel)", data.tile_size,
                    data.tile_metres_per_pixel),
        fmt::format("{} px at {:.5f} m per pixel", w.tile_size, w.tile_metres_per_pixel));
  }
}

SourceOutput SearchSource::measure(const SourceFrame& frame) {
  search_.reset();
  events_.clear();
  milliseconds_ = 0.0;
  SourceOutput out;
  if (!lock_.lost()) {
    grid_.reset();  // a loss starts its hypotheses afresh
    return out;
  }
  if (grid_) grid_->addMotion(toPose2(frame.motion));
  if (!lock_.due(frame.index, frame.travelled_m)) return out;
  const Stopwatch stopwatch;
  search_ = search(frame, &out.gap, &out.warning);
  if (search_->found) {
    search_->lookalike_log_odds = lookalikeLogOdds(
        config_, search_->start,
        lock_.monitor().doubtForSearches(frame.predicted_covariance.topLeftCorner<2, 2>()),
        search_->found->pose);
    weighInGrid(frame, &out);
    // Overruled, the window takes the grid's estimate (weighInGrid) instead of the search.
    if (!search_->lookalike() && !search_->overruled) {
      // The search enters the window as a wide fix: the searches, the start prior and the
      // odometry together are the estimate the next search starts from.
      out.measurements.push_back(
          smoother_.absolute(Key(frame.index), {search_->found->pose, search_->found->covariance}));
    }
  }
  milliseconds_ = stopwatch.milliseconds();
  return out;
}

SearchAttempt SearchSource::search(const SourceFrame& frame, GapKind* gap,
                                   std::string* warning) const {
  SearchAttempt attempt;
  attempt.start = toPose2(frame.predicted);
  std::vector<Pose2> outputs;  // of the probes that completed
  for (const Pose2& start : probeStarts(config_, attempt.start)) {
    SearchProbe probe{start, {}};
    Pose2 current = start;
    for (int pass = 0; pass < config_.passes; ++pass) {
      GapKind probe_gap = GapKind::kNone;
      std::string probe_warning;
      const FixAttempt fix =
          map_.refine(frame.index, frame.scan, current, wide_, &probe_gap, &probe_warning);
      if (!fix.measured) {  // a gap (its tile off the map, say): this probe ends here
        if (*gap == GapKind::kNone) {
          *gap = probe_gap;
          *warning = probe_warning;
        }
        break;
      }
      current = *fix.measured;
      probe.passes.push_back(current);
    }
    if (int(probe.passes.size()) == config_.passes) outputs.push_back(current);
    attempt.probes.push_back(std::move(probe));
  }
  if (!outputs.empty()) {
    attempt.found = combineProbes(config_, attempt.start, outputs);
    // A frame's gap is what kept it from a measurement; the search gave one.
    *gap = GapKind::kNone;
    warning->clear();
  }
  return attempt;
}

void SearchSource::weighInGrid(const SourceFrame& frame, SourceOutput* out) {
  if (!config_.grid.enabled) return;
  const Pose2 prediction = toPose2(frame.predicted);
  Eigen::Matrix3d doubt = planarCovariance(frame.predicted_covariance);
  doubt.topLeftCorner<2, 2>() = lock_.monitor().doubtForSearches(doubt.topLeftCorner<2, 2>());
  if (!grid_) grid_.emplace(config_.grid, searchErrorModel(config_), prediction, doubt);
  grid_->addSearch(search_->found->pose, search_->start.yaw);
  const HypothesisGrid::Estimate estimate = grid_->estimate();
  search_->grid = estimate;
  const Eigen::Vector3d e = planarError(prediction, estimate.pose);
  search_->grid_mahalanobis_squared = e.dot((doubt + estimate.covariance).ldlt().solve(e));
  search_->overruled = grid_->searches() >= config_.grid.min_searches &&
                       estimate.mass >= config_.grid.confidence && !estimate.at_edge &&
                       search_->grid_mahalanobis_squared >
                           chiSquareQuantile(3, config_.grid.overrule_gate_confidence);
  if (!search_->overruled) return;
  // The window forgets what it took since the loss: its motion into this frame is as unsure as
  // the window was at the loss, so the grid's estimate, not the past, places it.
  const Eigen::Matrix3d& prior = grid_->prior();
  const double xy = std::max(prior(0, 0), prior(1, 1));
  out->forget.diagonal() << xy, xy, 0.0, 0.0, 0.0, prior(2, 2);
  out->measurements.push_back(
      smoother_.absolute(Key(frame.index), {estimate.pose, estimate.covariance}));
}

void SearchSource::decided(const std::vector<UnaryDecision>& decisions, const WindowAfter& window) {
  if (!search_) return;
  if (!decisions.empty()) search_->decision = decisions.front().decision;
  const bool confirmed = !search_->overruled && search_->decision == GateDecision::kAccepted &&
                         lock_.monitor().confirms(search_->found->pose, search_->start);
  if (auto how = lock_.monitor().afterSearch(confirmed, window.covariance)) {
    events_.push_back({LockEvent::Kind::kRecovered, std::move(*how)});
  }
}

void SearchSource::record(FusionFrame* out) const {
  if (search_) out->search = search_;
  out->lock_events.insert(out->lock_events.end(), events_.begin(), events_.end());
  out->lost = lock_.lost();
  out->pidloc_ms += milliseconds_;
}

}  // namespace pidloc
