#pragma once
// Relocalization: when the tracker has lost lock, find the vehicle again with the wide
// (+-20 m, +-10 deg) single-frame model before trusting the tracker's fixes again.
//
// Why. The tracker (trained on +-5 m / +-5 deg starts) refines a prediction only inside that
// capture range; outside it a fix lies about as far off as the prediction it started from
// (issue 14: 24 m predicted, 24.5 m measured). The gate then rejects every fix, or accepts ones
// that only echo the prediction, and a lost run never comes back.
//
// When it is lost (LockMonitor): the prediction's horizontal 1-sigma (largest eigenvalue of its
// x-y covariance) or its yaw sigma exceeds the tracker's capture range (capture_sigma_*: a
// kidnapped start, a long map gap), or `lost_after_rejections` fixes in a row failed the gate
// (the prediction is confidently wrong, as after KITTI 02's odometry burst).
//
// How it searches. Every search_interval_m while lost the wide model refines the window's
// prediction `passes` times, each pass from the previous one's output with the tile cut around that
// output (the honest protocol: no pass sees a tile centred on anything but its own start). The last
// pass's output enters the window as a wide fix (searchCovariance), so the next search starts
// from the start prior, the odometry and every search so far together. A search result alone
// is not trusted: lock is found again once `agree_searches` searches in a row passed the
// window's gate, i.e. agreed through the odometry with the searches before them, and the
// window's prediction is back inside the capture range. The tracker's fixes then take over.
//
// The wide model's errors are not round: across the road it is good (lateral R@1m 0.67 on
// test2), along it it is not (longitudinal R@5m 0.44), and on a straight road it can be biased
// along the road from frame to frame (calibration drive c06: 5 to 20 m behind the truth, every
// search). So a search is a fix with sigma_cross across the predicted heading and sigma_along
// along it: along-road position comes from the next bend, where the old along-track direction
// is seen across. Starting each search from the previous search's result instead let that bias
// add up (a walk of 200 m on c06).
//
// Not detected: a tracker that is off but whose fixes pass the gate because they echo an
// equally-off prediction. Nothing online separates that from good tracking without a second,
// independent measurement; the wide model could be run now and then as one (not done).

#include <optional>
#include <string>

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

struct RelocalizationConfig {
  bool enabled = true;
  std::string model;                   // the wide single-frame model; "" = models/pidloc_cpu_pid.pt
  double capture_sigma_xy_m = 2.5;     // lost when the prediction's horizontal 1-sigma exceeds it
  double capture_sigma_yaw_deg = 2.5;  // ... or its yaw 1-sigma exceeds this
  int lost_after_rejections = 3;       // ... or this many fixes in a row failed the gate
  double search_interval_m = 10.0;     // metres travelled between searches while lost
  int passes = 2;                      // wide-model refinements per search, each from the last
  double search_sigma_cross_m = 2.0;   // 1 sigma of a search as a fix: across the heading,
  double search_sigma_along_m = 10.0;  // ... along it
  double search_sigma_yaw_deg = 4.0;   // ... and in yaw
  int agree_searches = 3;              // searches in a row that must pass the window's gate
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
  std::optional<std::string> afterFix(bool accepted);
  // After a search reached the gate while lost: finds lock again, and says how, once
  // agree_searches in a row passed it and the window (`window_covariance`, after the search)
  // is inside the capture range.
  std::optional<std::string> afterSearch(bool accepted, const Matrix6d& window_covariance);

 private:
  std::optional<std::string> lose(std::optional<std::string> reason);

  RelocalizationConfig config_;
  bool lost_ = false;
  int rejections_in_row_ = 0;  // tracker fixes, while locked
  int searches_in_row_ = 0;    // searches that passed the gate, while lost
};

// A search's (x, y, yaw) covariance in the map frame at heading `yaw`.
Eigen::Matrix3d searchCovariance(const RelocalizationConfig& config, double yaw);

}  // namespace pidloc
