#pragma once
// CrossViewFusion: the loop of `pidloc run`. Every scan goes through LiDAR odometry into the
// sliding-window smoother; every `localization.interval_m` metres PIDLoc refines the smoother's
// predicted pose against the satellite tile cut around it, and its estimate, with the covariance
// head's calibrated covariance, enters the window as a gated, robust AbsolutePoseFactor. After
// the one coarse fix that starts the run there is no other absolute information.
//
// Frames. The smoother's state is the vehicle (IMU) pose T in the satellite map's frame
// (East-North-Up at the map's origin): that is the body PIDLoc estimates (x, y, yaw) of. LiDAR
// odometry measures the LiDAR's motion M_l; with V = T_imu_velo the vehicle moves by
//   M_v = V M_l V^-1.
// In geometry/lie.h's tangent (t + d_t, R Exp(d_theta)) the perturbed M_l gives, to first order,
//   d_theta_v = R_V d_theta,   d_t_v = R_V d_t + R_V R_l [a]x d_theta,   a = R_V^T t_V
// (from R_V R_l Exp(d_theta) R_V^T = R_v Exp(R_V d_theta) and the translation
// t_v = R_V t_l + t_V - R_V R_l a), so Sigma_v = J Sigma_l J^T with
//   J = [ R_V  R_V R_l [a]x ; 0  R_V ].
//
// Each frame's odometry is checked against the accelerometers (pipeline/odometry_check.h): a
// frame whose velocity they contradict (KITTI 02's burst of over-tracking, an under-tracked
// start-up) enters the window with the accelerometers' motion instead. The odometry-only
// trajectory keeps the odometry's own.
//
// Roll and pitch come from the accelerometers: every gravity.window_s a GravityEstimator
// reading (the OXTS packets' specific force fitted to the odometry's positions, which takes the
// vehicle's own acceleration out) enters the window as a GravityFactor.
//
// Height comes from a terrain model when the run has one: every elevation.interval_m the DEM's
// plane at the predicted position enters the window as a HeightFactor (the vehicle
// body_height_m above it).
//
// Relocalization (pipeline/relocalization.h): when the prediction is beyond the tracker's
// capture range or its fixes keep failing the gate, the tracker's fixes stop; the wide
// single-frame model searches every search_interval_m from one or more starts along the road,
// each search a wide fix in the window (along the road only where its probes agreed), until the
// searches pass the window's gate (agree through the odometry) within the tracker's range of the
// prediction and the window is back inside the capture range. Every search since the loss is also
// weighed against every place the vehicle may be (a grid of rigid corrections to the odometry:
// hypothesis_grid.h); when the grid is sure and the window's prediction fails its gate against the
// grid, the window forgets its past at that frame (its odometry covariance grows by the doubt it
// had at the loss) and takes the grid's estimate. Tracker fixes that keep failing the gate but
// agree with each other re-anchor the window instead of losing lock: it forgets by their offset
// and takes the last. Every loss, recovery and re-anchoring is a LockEvent of its frame.
//
// Bad input never stops the run: an unreadable scan becomes a failed odometry frame (the
// constant-velocity prediction with failed_sigma_*), a missing image, a tile outside the map or
// over no-data pixels, or a frame with no LiDAR point in view skips that fix. Each is reported
// in the frame's `gap` and `warning`.

#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/frontend/io/elevation_map.h"
#include "pidloc/frontend/io/satellite_map.h"
#include "pidloc/frontend/io/sequence.h"
#include "pidloc/frontend/odometry/lidar_odometry.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/pipeline/fusion_config.h"
#include "pidloc/pipeline/gravity_estimator.h"
#include "pidloc/pipeline/relocalization.h"

namespace pidloc {

// One PIDLoc fix attempt.
struct FixAttempt {
  Pose2 predicted;                // map frame: where PIDLoc started (the smoother's prediction)
  std::optional<Pose2> measured;  // PIDLoc's estimate, when it ran
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of `measured`, floors included
  std::optional<AbsoluteMeasurement> factor;  // what the window was given (fix_error_model.h)
  GateDecision decision = GateDecision::kNone;
  double mahalanobis_squared = 0.0;  // the gate's statistic
};

// One probe of a relocalization search: the wide model's passes from `start` (map frame).
struct SearchProbe {
  Pose2 start;
  std::vector<Pose2> passes;  // each pass's output; fewer than configured when one failed
};

// One relocalization search from the window's prediction `start` (relocalization.h).
struct SearchAttempt {
  Pose2 start;
  std::vector<SearchProbe> probes;
  std::optional<SearchFix> found;  // the completed probes' consensus; none when no probe completed
  // Log odds that `found` is a look-alike (relocalization.h); > 0: it was not given to the window.
  double lookalike_log_odds = -std::numeric_limits<double>::infinity();
  // The hypothesis grid's verdict after this search (hypothesis_grid.h), when it is on.
  std::optional<HypothesisGrid::Estimate> grid;
  double grid_mahalanobis_squared = 0.0;  // of the window's prediction against the grid's estimate
  bool overruled = false;  // the window was overruled: it forgot its past and took the grid's
  GateDecision decision = GateDecision::kNone;  // of `found` as a wide fix, when it was given

  bool lookalike() const { return found && lookalike_log_odds > 0.0; }
};

struct LockEvent {
  // kReanchored: fixes that failed the gate but agreed re-anchored the window; lock was kept.
  enum class Kind { kNone, kLost, kRecovered, kReanchored };
  Kind kind = Kind::kNone;
  std::string reason;  // why lock was lost, how it was found again, or why the window moved
};

enum class GapKind { kNone, kScan, kImage, kMap, kView };
const char* gapName(GapKind kind);  // "", "scan", "image", "map", "view"

struct FusionFrame {
  std::size_t index = 0;
  double time = 0.0;
  Pose3 odometry_pose = Pose3::Identity();          // odometry alone, anchored at the initial fix
  Matrix6d odometry_covariance = Matrix6d::Zero();  // of the motion since the previous frame
  Pose3 online_pose = Pose3::Identity();  // the smoother's estimate once this frame was added
  Matrix6d online_covariance = Matrix6d::Zero();  // its covariance (lie.h tangent)
  bool keyframe = false;
  unsigned odometry_flags = 0;
  OdometryCheckResult odometry_check;  // the odometry against the accelerometers (odometry_check.h)
  std::optional<FixAttempt> fix;       // the tracker's, while it has lock
  std::optional<SearchAttempt> search;    // the wide model's, while it has not
  std::vector<LockEvent> lock_events;     // lock lost and/or found at this frame
  bool lost = false;                      // no lock after this frame
  std::optional<GravityReading> gravity;  // when this frame closed an accelerometer window
  GateDecision gravity_decision = GateDecision::kNone;  // the smoother's, if it got one
  bool height_attempted = false;                        // a DEM height was due at this frame
  std::optional<TerrainPlane> terrain;                  // the DEM's plane, when it had data there
  GateDecision height_decision = GateDecision::kNone;
  GapKind gap = GapKind::kNone;
  std::string warning;  // names the frame and what was wrong; empty when nothing was
  double odometry_ms = 0.0, pidloc_ms = 0.0, backend_ms = 0.0;  // scan reading in odometry_ms
};

// The initial vehicle pose from the first frame's true pose and the configured error (x, y in
// the map frame, yaw about the map's up axis), and its 6x6 covariance (lie.h tangent).
Pose3 initialFixPose(const Pose3& true_pose, const InitialFixConfig& config);
Matrix6d initialFixCovariance(const InitialFixConfig& config);

// The twist of OXTS packet (vf, vl, vu, wf, wl, wu).
Vector6d twistOf(const OxtsPacket& packet);
// The accelerometers' specific force (ax, ay, az) of an OXTS packet, vehicle frame, m/s^2.
Eigen::Vector3d specificForceOf(const OxtsPacket& packet);

// Covariance of V M V^-1 from that of M (see above).
Matrix6d conjugatedMotionCovariance(const Pose3& V, const Pose3& motion,
                                    const Matrix6d& covariance);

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
  struct DueMeasurements {
    Matrix6d forget = Matrix6d::Zero();  // added to the frame's odometry covariance
    std::optional<AbsoluteMeasurement> absolute;
    std::optional<GravityMeasurement> gravity;
    std::optional<HeightMeasurement> height;
  };
  // step()'s named steps, in order.
  OdometryStep trackOdometry(FusionFrame* out);
  // trackOdometry's last step: the frame's motion against the accelerometers (odometry_check.h).
  void checkAgainstAccelerometers(unsigned odometry_flags, OdometryStep* step, FusionFrame* out);
  DueMeasurements measure(const OdometryStep& odometry, const Pose3& predicted, FusionFrame* out);
  // measure()'s test of a tracker fix against the rejected fixes before it (relocalization.h,
  // "A window its own fixes disprove"): when they agree, the window forgets into this frame.
  void reanchorOnAgreeingFixes(const Pose3& predicted, const Matrix6d& predicted_covariance,
                               FusionFrame* out, DueMeasurements* due);
  void updateWindow(const OdometryStep& odometry, const DueMeasurements& due, FusionFrame* out);
  void keepAnchor(const Pose3& motion, bool keyframe);

  std::optional<PointCloud> nextScan(std::string* error);
  // `model` refines `start` against the tile cut around it.
  FixAttempt attemptFix(std::size_t frame, const std::optional<PointCloud>& scan,
                        const Pose2& start, const PidlocLocalizer& model, GapKind* gap,
                        std::string* warning) const;
  SearchAttempt search(std::size_t frame, const std::optional<PointCloud>& scan,
                       const Pose3& predicted, GapKind* gap, std::string* warning) const;
  // Weighs a found search in the hypothesis grid and says whether the grid overrules the window
  // (hypothesis_grid.h); when it does, `due` gets the grid's estimate and the window's forgetting.
  void weighInGrid(const Pose3& predicted, const Matrix6d& predicted_covariance,
                   SearchAttempt* attempt, DueMeasurements* due);

  FusionConfig config_;
  const Sequence& sequence_;
  const SatelliteMap& map_;
  const PidlocLocalizer& localizer_;
  Pose3 vehicle_from_lidar_;
  Pose3 initial_pose_;
  Pose3 odometry_pose_;  // the odometry's alone, faults included, anchored at the initial fix
  odometry::LidarOdometry odometry_;
  KeyframeSmoother smoother_;
  std::size_t next_ = 0;
  std::future<PointCloud> prefetch_;
  const ElevationMap* elevation_ = nullptr;
  double distance_since_fix_ = 0.0;
  double distance_since_height_ = 0.0;
  GravityEstimator gravity_;
  OdometryCheck odometry_check_;
  const PidlocLocalizer* wide_ = nullptr;  // relocalization on when set
  LockMonitor lock_;
  std::optional<HypothesisGrid> grid_;  // while lost, from the first search
  // For the smoothed trajectory: each frame's last keyframe and its vehicle motion since then.
  std::vector<std::pair<Key, Pose3>> anchors_;
  Pose3 since_keyframe_ = Pose3::Identity();
  Key last_keyframe_ = 0;
};

}  // namespace pidloc
