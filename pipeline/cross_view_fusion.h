#pragma once
// CrossViewFusion: the loop of `pidloc run`. Every scan goes through LiDAR odometry into the
// sliding-window smoother; the measurement sources (measurement_source.h) add what they measure
// at the frame: the PIDLoc tracker's fixes against the satellite map every
// localization.interval_m (tracker_source.h), relocalization searches while it has no lock
// (search_source.h), gravity from the accelerometers (gravity_source.h) and height from a terrain
// model (height_source.h). After the one coarse fix that starts the run there is no other
// absolute information.
//
// One frame is five steps, as KISS-ICP's RegisterFrame:
//   1. odometry: the scan registered, its motion carried to the vehicle and checked against the
//      accelerometers;
//   2. predict: the window's latest pose moved by that motion;
//   3. measure: every source, in order, given the frame and the prediction;
//   4. update: the window takes the odometry with every source's measurements in one
//      KeyframeSmoother::addFrame, which gates each;
//   5. feed back: every source gets the window's decisions on its own measurements, then writes
//      its record of the frame.
//
// Frames. The smoother's state is the vehicle (IMU) pose T in the satellite map's frame
// (East-North-Up at the map's origin): that is the body PIDLoc estimates (x, y, yaw) of. LiDAR
// odometry measures the LiDAR's motion M_l; with V = T_imu_velo the vehicle moves by
// M_v = V M_l V^-1, with the covariance conjugatedMotionCovariance() gives (geometry/lie.h).
//
// Each frame's odometry is checked against the accelerometers (odometry_check.h): a frame whose
// velocity they contradict (KITTI 02's burst of over-tracking, an under-tracked start-up) enters
// the window with the accelerometers' motion instead. The odometry-only trajectory keeps the
// odometry's own.
//
// Bad input never stops the run: an unreadable scan becomes a failed odometry frame (the
// constant-velocity prediction with failed_sigma_*), a time gap (time_gap.max_periods median
// periods or more between scans) restarts the odometry and makes the window forget
// (fusion_config.h's TimeGapConfig), and a source that cannot measure says why in the frame's
// `gap` and `warning`.

#include <future>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/frontend/odometry/lidar_odometry.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/io/elevation_map.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/sequence.h"
#include "pidloc/pipeline/fusion_config.h"
#include "pidloc/pipeline/fusion_frame.h"
#include "pidloc/pipeline/map_localizer.h"
#include "pidloc/pipeline/measurement_source.h"
#include "pidloc/pipeline/tracker_lock.h"

namespace pidloc {

class CrossViewFusion {
 public:
  // `sequence` must be a raw drive (it needs the IMU calibration); the map's resolution must be
  // the model's data.tile_metres_per_pixel, and the model needs a covariance head. DataError
  // otherwise. The references must outlive the fusion.
  // `elevation`, when given, is the terrain model for the height factor (same origin as the
  // map, else DataError); it must outlive the fusion too.
  // `wide`, when given and config.relocalization.enabled, is the single-frame model that
  // searches while the tracker has no lock (same data configuration as `localizer`, else
  // DataError); it must outlive the fusion. Without it the tracker's fixes never stop.
  // `initial_twist`, when given, is the vehicle's velocity at the start in its own frame
  // (v_forward, v_left, v_up in m/s, then the angular rates in rad/s), as the INS behind the
  // start fix measures it; it seeds the odometry's constant-velocity model.
  CrossViewFusion(const FusionConfig& config, const Sequence& sequence, const SatelliteMap& map,
                  const PidlocLocalizer& localizer, const Pose3& initial_pose,
                  const std::optional<Vector6d>& initial_twist = std::nullopt,
                  const ElevationMap* elevation = nullptr, const PidlocLocalizer* wide = nullptr);
  ~CrossViewFusion();

  // One more measurement source, after the configured ones; it measures from the next frame on.
  void addSource(std::unique_ptr<MeasurementSource> source);

  bool done() const { return next_ >= sequence_.size(); }
  FusionFrame step();  // processes the next frame

  // One vehicle pose per processed frame: each keyframe's smoothed estimate (as it left the
  // window, or its current one) carried to the frames after it by their odometry.
  std::vector<Pose3> smoothedTrajectory() const;
  const KeyframeSmoother& smoother() const { return smoother_; }

 private:
  struct OdometryStep {
    std::optional<PointCloud> scan;    // none when unreadable
    Pose3 motion = Pose3::Identity();  // the vehicle's, since the previous frame
    Matrix6d covariance = Matrix6d::Zero();
    unsigned flags = 0;
  };
  // step()'s named steps, in order.
  OdometryStep trackOdometry(FusionFrame* out);
  SourceFrame predict(const OdometryStep& odometry, double time) const;
  std::vector<SourceOutput> measure(const SourceFrame& frame, FusionFrame* out);
  void update(const OdometryStep& odometry, std::vector<SourceOutput> measured, FusionFrame* out);
  void feedBack(const std::vector<std::size_t>& counts, FusionFrame* out);

  // trackOdometry's last steps: after a time gap, the window forgets what a car could have moved
  // meanwhile; otherwise the frame's motion is checked against the accelerometers
  // (odometry_check.h).
  void forgetOverTimeGap(double interval, OdometryStep* step, FusionFrame* out);
  void checkAgainstAccelerometers(unsigned odometry_flags, OdometryStep* step, FusionFrame* out);
  std::optional<PointCloud> nextScan(std::string* error);
  void keepAnchor(const Pose3& motion, bool keyframe);

  FusionConfig config_;
  const Sequence& sequence_;
  MapLocalizer map_;
  Pose3 vehicle_from_lidar_;
  Pose3 initial_pose_;
  Pose3 odometry_pose_;  // the odometry's alone, faults included, anchored at the initial fix
  odometry::LidarOdometry odometry_;
  OdometryCheck odometry_check_;
  KeyframeSmoother smoother_;
  TrackerLock lock_;            // shared by the tracker and the search
  double median_period_ = 0.1;  // s, between scans: what a time gap is measured in
  std::vector<std::unique_ptr<MeasurementSource>> sources_;
  std::size_t next_ = 0;
  std::future<PointCloud> prefetch_;
  // For the smoothed trajectory: each frame's last keyframe and its vehicle motion since then.
  std::vector<std::pair<Key, Pose3>> anchors_;
  Pose3 since_keyframe_ = Pose3::Identity();
  Key last_keyframe_ = 0;
};

}  // namespace pidloc
