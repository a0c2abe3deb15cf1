#pragma once
// Relocalization: when the tracker has lost lock, find the vehicle again with the wide
// (+-20 m, +-10 deg) single-frame model before trusting the tracker's fixes again.
//
// Why. The tracker (trained on +-5 m / +-5 deg starts) refines a prediction only inside that
// capture range; outside it a fix lies about as far off as the prediction it started from (from
// a prediction 24 m off, a fix 24.5 m off). The gate then rejects every fix, or accepts ones that
// only echo the prediction, and a lost run never comes back.
//
// When it is lost (LockMonitor): the prediction's horizontal 1-sigma (largest eigenvalue of its
// x-y covariance) or its yaw sigma exceeds the tracker's capture range (capture_sigma_*: a
// kidnapped start, a long map gap), or `lost_after_rejections` fixes in a row failed the gate
// (the prediction is confidently wrong, as after KITTI 02's odometry burst).
//
// How it searches. Every search_interval_m while lost the wide model probes from `probes` starts
// spread probe_spacing_m apart along the predicted heading, the middle one at the window's
// prediction; each probe refines its start `passes` times, each pass from the previous one's
// output with the tile cut around that output (the honest protocol: no pass sees a tile centred
// on anything but its own start). combineProbes() turns the probes into one wide fix:
//  - across the heading the wide model is good (on two kidnapped calibration drives every
//    search from 15 m off ended within 2 m across the road), so the fix takes the probes' median
//    offset across it, with sigma search_sigma_cross_m;
//  - along the road it is poor and can be biased (a search that starts 15 m ahead of the truth
//    can end further ahead, pushing the error on search after search, and a window fed such
//    searches walks tens of metres off). So the along-road offset counts only when it is
//    observed: when at least agree_probes probes, started probe_spacing_m or more apart along
//    the road, ended within agree_along_m of each other. Their mean is then the fix's
//    along-road position, with sigma search_sigma_along_m. When they do not agree (an echo, a
//    straight road with nothing to place the car along it), the fix keeps the prediction's
//    along-road position with sigma search_sigma_along_unobserved_m, i.e. it says nothing along
//    the road, and the along-road position comes from the start prior and the odometry until a
//    bend, where the old along-road direction is seen across, or a place the probes agree on.
// Every search starts from the window's prediction, so nothing a search got wrong along the road
// can add up from search to search.
//
// With the shipped wide model one probe is best (probes = 1), i.e. searches say nothing along
// the road: on the kidnapped calibration drives, fewer than half of the searches whose probes
// agreed along the road ended closer to the truth there than they started, and a false
// agreement, given search_sigma_along_m, pulls the window into the capture range at the wrong
// place. With one probe a kidnapped window finds its along-road position at the first bend; on a
// straight road it stays off along the road, honestly so (its along-road sigma stays wide, and
// lock stays lost). The probes are there for a wide model that is good along the road.
//
// Look-alikes. A search's error across the road is mostly small, but now and then the wide
// model ends on a look-alike place metres away, and such searches come in runs (after a long map
// gap, several in a row 11-13 m across the road from a window 0.5 m off). As fixes they pass the
// gate while the window is wide, and they drag a window that was right, after which the good
// searches fail the gate. So before a search enters the window it is tested against a
// two-component model of its across-road error: a core N(0, sigma_c^2) with probability 1 - w,
// a look-alike N(0, sigma_l^2) with probability w. With the window's predicted across-road
// variance p (the prediction's x-y covariance on the axis across its heading) and the search's
// across-road offset from the prediction nu, the innovation is N(0, p + sigma^2) under either
// component, and the search is a look-alike when that component explains nu better:
//     w N(nu; 0, p + sigma_l^2) > (1 - w) N(nu; 0, p + sigma_c^2).
// The test weighs the offset against the window's own doubt: 11 m from a window that is 2.8 m
// sure is a look-alike, 15 m from one that is 20 m unsure (a kidnapped start) or 16 m at a bend
// from one that is 6.5 m unsure along the old road is not. A look-alike is not given to the
// window (searches.csv says so) and counts as a search that did not confirm. The window, left
// alone, grows its own doubt with the odometry, so a window that is wrong and sure of itself is
// not locked out for good. tools/search_error_model.py fits sigma_c, sigma_l and w
// (lookalike_*) by expectation-maximization on calibration runs' searches.csv; the defaults,
// 0.96 m, 9.85 m and 0.17, come from the kidnapped calibration drives, on which every
// look-alike the test set aside was more than 4 m off across the road. Its weakness: it trusts
// the window's doubt. A window made sure of itself by a few searches (they are correlated, and
// each is a 2 m fix) but still wrong takes the good searches that would correct it for
// look-alikes until the odometry widens it again. Tried and not adopted: inflating the
// searches' sigmas by their correlation time (about 12 searches); a kidnapped start then never
// recovered.
//
// A window the gate disproved. The test trusts the window's doubt, which is right when lock was
// lost because that doubt grew past the capture range (a kidnapped start, a map gap: the
// covariance is wide and honest). When lock was lost because lost_after_rejections fixes in a
// row failed the gate, the window's covariance is the thing the gate found wrong: the fixes lay
// farther from the prediction than it allows. Weighed against it, the searches that would
// correct the window look like look-alikes (after an injected odometry burst, lock was lost with
// the window 9.8 m off and sure of itself, and nearly every search, 0-3 m off across the road,
// was set aside, for good). So after such a loss the test takes the window to be at least as
// unsure as the tracker's trained range (2 capture sigmas, +-5 m: the fixes failed because the
// truth lies about that far off or more) on every axis, until lock is found again. The value is
// the tracker's range, not fitted. The window's gate is left as it is.
//
// A window the searches disprove (hypothesis_grid.h). The look-alike test still trusts the
// window's doubt whenever the gate did not disprove it, and a window made sure of itself by a run
// of look-alikes it took while wide sets aside the good searches after it. Every search since
// the loss is therefore also weighed against every rigid correction of the odometry's chain
// since then, with the same mixture, and when that grid is sure (90 % of its mass in one
// component) and the window's prediction fails a chi-square(3) gate against the grid's
// estimate, the window forgets its past at that frame and takes the estimate. It changes
// nothing where the grid agrees with the window: on the development runs (kidnapped and unsure
// starts) it overruled the window only on the one that had taken such a run of look-alikes.
// The gate is chi-square(3) at 0.99: the window's own 0.999 would not have overruled a window
// 10 m off across the road when the grid was 0.8 m off and 95 % sure (Mahalanobis squared
// 13.2). Not solved by it: a window wrong only along a straight road, where the grid is as
// unsure as the window. Tried and not adopted: a search entering the window only when the
// search before it agreed with it through the odometry (a chi-square(1) test across the road,
// counted only when the pair could fail it). Look-alikes come in runs and agree with each other,
// and the first good search was held back: kidnapped starts recovered later or never (one of
// four gained).
//
// A window its own fixes disprove. When the gate rejects lost_after_rejections tracker fixes in a
// row, lock is lost and the wide model searches; with a sharp tracker that is often wrong about
// who is wrong. Such a streak can be a window a few metres off and sure of itself after a
// recovery, and fixes that are right: predictions 5-6 m off, the rejected fixes 0.1-0.7 m off,
// their offsets from the prediction agreeing with each other. Declaring a loss there throws the
// good fixes away for a long search with the weaker wide model. So a fix that would fail the
// gate as the last of such a streak, and whose offset from the prediction agrees with those of
// the rejected fixes before it (each pair within chi-square(3) at the window's gate confidence,
// given the two fixes' covariances), re-anchors the window (tracker_source.h): its motion into
// the frame forgets by the offset (at least the tracker's trained range, 2 capture sigmas, on x,
// y and yaw), so the fix passes the gate and places it. Lock is kept (a LockEvent of its own).
// Fixes that disagree with each other are the ambiguity the loss is for, and lock is lost. The
// test asks nothing of the data but agreement (its one number is the window's own gate
// confidence): three fixes 10 m or more apart along the road, each from its own tile, that agree
// on a shift of the window are independent evidence that the window, not the fixes, is wrong.
// Where no such streak forms, the rule changes nothing.
//
// A search result alone is not trusted: lock is found again once `agree_searches` searches in a
// row confirmed the window's prediction, each passing the window's gate (agreeing through the
// odometry with the searches before it) and landing within the tracker's trained range of the
// prediction (2 capture sigmas: +-5 m, +-5 deg), and the window is back inside the capture
// range. The tracker's fixes then take over. The gate alone passes anything while the window is
// wide: on the kidnapped calibration drives it let lock be "found" 11-39 m off after searches
// that each moved the window 9-16 m, none of which lands within the tracker's range.
//
// Not detected: a tracker that is off but whose fixes pass the gate because they echo an
// equally-off prediction. Nothing online separates that from good tracking without a second,
// independent measurement; the wide model could be run now and then as one (not done).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"
#include "pidloc/pipeline/hypothesis_grid.h"

namespace pidloc {

struct RelocalizationConfig {
  bool enabled = true;
  std::string model;                // the wide single-frame model; "" = models/pidloc_cpu_wide.pt
  double capture_sigma_xy_m = 2.5;  // lost when the prediction's horizontal 1-sigma exceeds it
  double capture_sigma_yaw_deg = 2.5;  // ... or its yaw 1-sigma exceeds this
  int lost_after_rejections = 3;       // ... or this many fixes in a row failed the gate
  bool reanchor = true;                // ... unless they agree: then they re-anchor the window
  double search_interval_m = 10.0;     // metres travelled between searches while lost
  int probes = 1;                      // wide-model starts per search, along the heading ...
  double probe_spacing_m = 10.0;       // ... this far apart, the middle one at the prediction
  int passes = 2;                      // wide-model refinements per probe, each from the last
  int agree_probes = 2;                // probes that must end within agree_along_m along the road
  double agree_along_m = 4.0;          // ... for the search to place the car along it
  double search_sigma_cross_m = 2.0;   // 1 sigma of a search as a fix: across the heading,
  double search_sigma_along_m = 4.0;   // ... along it when the probes agreed there,
  double search_sigma_along_unobserved_m = 1000.0;  // ... when they did not,
  double search_sigma_yaw_deg = 4.0;                // ... and in yaw
  // A search's across-road error (the defaults are SearchErrorModel's): the core's 1 sigma,
  double lookalike_core_sigma_m = SearchErrorModel{}.core_sigma_m;
  double lookalike_sigma_m = SearchErrorModel{}.lookalike_sigma_m;  // ... a look-alike's,
  double lookalike_weight = SearchErrorModel{}.lookalike_weight;    // ... how often; 0: no test
  int agree_searches = 3;  // searches in a row that must pass the gate and confirm the prediction
  HypothesisGridConfig grid;  // every search since the loss against every place (hypothesis_grid.h)
};

// The look-alike mixture of a configuration, as the hypothesis grid weighs searches with it.
SearchErrorModel searchErrorModel(const RelocalizationConfig& config);

// A tracker fix's offset from the prediction it started at (x, y, yaw, map frame; yaw wrapped)
// and the covariance it entered the window with.
struct FixOffset {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// Whether the tracker has lock: the state, the streaks that change it, and the reasons.
class LockMonitor {
 public:
  explicit LockMonitor(const RelocalizationConfig& config) : config_(config) {}

  bool lost() const { return lost_; }
  // The reason a prediction (covariance in lie.h's tangent) is beyond the tracker's capture
  // range, if it is. Changes nothing.
  std::optional<std::string> beyondCapture(const Matrix6d& predicted_covariance) const;
  // Before a fix with lock: loses it, and says why, when the prediction is beyond capture.
  std::optional<std::string> beforeFix(const Matrix6d& predicted_covariance);
  // After a tracker fix reached the gate: loses lock, and says why, once enough failed in a row.
  std::optional<std::string> afterFix(bool accepted, const FixOffset& fix = {});
  // Before a tracker fix with lock that would fail the gate (`fails_gate`): whether it re-anchors
  // the window (see "A window its own fixes disprove" above), and why: it would be the
  // lost_after_rejections-th failure in a row, and it agrees with every rejected fix before it.
  std::optional<std::string> reanchors(const FixOffset& fix, bool fails_gate,
                                       double agreement_confidence) const;
  // Whether a search's `found` pose confirms the window's `predicted` one: within the tracker's
  // trained range of it (2 x capture_sigma_xy_m in x-y, 2 x capture_sigma_yaw_deg in yaw).
  bool confirms(const Pose2& found, const Pose2& predicted) const;
  // After a search reached the gate while lost: finds lock again, and says how, once
  // agree_searches in a row passed it and confirmed the prediction (`confirmed`), and the window
  // (`window_covariance`, after the search) is inside the capture range.
  std::optional<std::string> afterSearch(bool confirmed, const Matrix6d& window_covariance);
  // The window's x-y covariance as the look-alike test should weigh a search against it (see
  // "A window the gate disproved" above): the window's own while that can be believed; after
  // lock was lost because fixes kept failing the gate, at least the tracker's trained range
  // (2 capture sigmas) on every axis until lock is found again.
  Eigen::Matrix2d doubtForSearches(const Eigen::Matrix2d& window_xy_covariance) const;
  // Whether lock was lost because fixes kept failing the gate (and is not found again yet).
  bool windowDisproved() const { return lost_ && disproved_; }

 private:
  std::optional<std::string> lose(std::optional<std::string> reason);

  RelocalizationConfig config_;
  bool lost_ = false;
  std::vector<FixOffset> rejected_;  // tracker fixes that failed the gate in a row, while locked
  int searches_in_row_ = 0;          // searches that passed the gate and confirmed, while lost
  bool disproved_ = false;           // lost because fixes kept failing the gate
};

// A search's (x, y, yaw) covariance in the map frame at heading `yaw`; `along_observed` picks
// search_sigma_along_m over search_sigma_along_unobserved_m.
Eigen::Matrix3d searchCovariance(const RelocalizationConfig& config, double yaw,
                                 bool along_observed);

// The log odds that a search `found` from `prediction` is a look-alike (see above), given the
// prediction's x-y covariance; > 0: it is. -infinity when lookalike_weight is 0.
double lookalikeLogOdds(const RelocalizationConfig& config, const Pose2& prediction,
                        const Eigen::Matrix2d& predicted_xy_covariance, const Pose2& found);

// Where a search's probes start: `probes` poses probe_spacing_m apart along `prediction`'s
// heading, centred on it, each with its heading.
std::vector<Pose2> probeStarts(const RelocalizationConfig& config, const Pose2& prediction);

// A search as a fix for the window: the probes' consensus (see above).
struct SearchFix {
  Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  bool along_observed = false;  // enough probes agreed along the road
  int agreeing = 0;             // the largest number of probes within agree_along_m along it
  double along_spread_m = 0.0;  // the probes' outputs' spread along the road (max - min)
};
// `outputs` are the probes' last passes, in the map frame (at least one).
SearchFix combineProbes(const RelocalizationConfig& config, const Pose2& prediction,
                        const std::vector<Pose2>& outputs);

}  // namespace pidloc
