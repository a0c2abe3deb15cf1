#pragma once
// KeyframeSmoother: a frame-rate front door to the SlidingWindowSmoother. Frames arrive with
// their odometry from the previous frame and, sometimes, measurements taken at that frame; the
// KeyframeSelector decides which become window poses (config.keyframe_on_absolute: every frame
// with a measurement does, else measurements on other frames are dropped), and each keyframe
// goes to the window as one update: its value, the odometry chained since the last keyframe as
// one relative factor, and its measurements.
//
// The measurements it builds (absolute(), gravity(), height()) carry this configuration's
// robust losses and gate policies: an x-y-yaw fix is gated with chi-square(3) at
// gate_confidence, gravity with chi-square(2) and height with chi-square(1) at the same
// confidence, each with its own rejection streak. A measurement of another type is any
// UnaryMeasurement with its own policy, passed to addFrame() beside them.

#include <optional>
#include <vector>

#include "pidloc/backend/keyframe_selector.h"
#include "pidloc/backend/sliding_window_smoother.h"
#include "pidloc/factors/m_estimator.h"

namespace pidloc {

struct SmootherConfig {
  WindowConfig window;               // lag_s must stay 0: frames have keys, not times, here
  double keyframe_distance_m = 1.0;  // new keyframe after this much translation ...
  double keyframe_angle_deg = 10.0;  // ... or this much rotation since the last one
  bool keyframe_on_absolute = true;  // a frame with a fix, a gravity or a height measurement
                                     // always becomes a keyframe (else it is dropped)
  MEstimator absolute_loss = MEstimator::huber();
  double gate_confidence = 0.99;  // chi-square gate on every measurement; <= 0 disables it
  int max_consecutive_rejections = 5;
  MEstimator gravity_loss = MEstimator::huber();
  // Gravity readings come every few seconds and are rarely wrong; a rejected one more often
  // means the window's tilt has gone off (odometry's rotation in a slow turn), so the streak is
  // short.
  int max_consecutive_gravity_rejections = 1;
  MEstimator height_loss = MEstimator::huber();
  int max_consecutive_height_rejections = 1;  // as for gravity
};

// The streams of the gate policies (UnaryDecision::stream).
inline constexpr const char* kAbsoluteStream = "absolute";
inline constexpr const char* kGravityStream = "gravity";
inline constexpr const char* kHeightStream = "height";
inline constexpr const char* kPriorStream = "prior";

struct AbsoluteMeasurement {
  Pose2 pose;  // map frame (x, y, yaw)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

struct GravityMeasurement {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the map's up axis in the body frame
  double sigma_rad = 0.01;                        // 1-sigma tilt error
};

struct HeightMeasurement {
  TerrainPlane terrain;      // the DEM's plane near the frame (map frame)
  double body_height = 0.0;  // the body above the ground under it, metres
  double sigma_m = 0.3;      // 1 sigma of the whole (DEM error, ride height)
};

struct SmootherUpdate {
  bool keyframe = false;
  GateDecision gravity = GateDecision::kNone;  // of a gravity measurement, when one came
  GateDecision height = GateDecision::kNone;   // of a height measurement, likewise
  GateDecision absolute = GateDecision::kNone;
  double absolute_mahalanobis_squared = 0.0;  // gate statistic, when a fix came
  std::vector<UnaryDecision> measurements;    // every measurement's, in the order given
  Pose3 pose = Pose3::Identity();             // estimate of the frame just added
  Matrix6d covariance = Matrix6d::Zero();     // its marginal covariance (lie.h tangent)
};

class KeyframeSmoother {
 public:
  // Throws std::invalid_argument for a bad configuration.
  explicit KeyframeSmoother(const SmootherConfig& config = {});

  // The first keyframe, from one prior. Throws if already initialized or on bad input.
  void initialize(Key key, const Pose3& pose, const Matrix6d& covariance);

  // This configuration's measurements of the three kinds, for `key`. Throw on bad input.
  UnaryMeasurement absolute(Key key, const AbsoluteMeasurement& measurement) const;
  UnaryMeasurement gravity(Key key, const GravityMeasurement& measurement) const;
  UnaryMeasurement height(Key key, const HeightMeasurement& measurement) const;

  // A new frame: `odometry` = T_previous^-1 T_key with its covariance (RelativePoseFactor's
  // convention), and the measurements taken at it (each for `key`). Keys must increase.
  SmootherUpdate addFrame(Key key, const Pose3& odometry, const Matrix6d& odometry_covariance,
                          std::vector<UnaryMeasurement> measurements);
  // The same with the three kinds this configuration builds.
  SmootherUpdate addFrame(Key key, const Pose3& odometry, const Matrix6d& odometry_covariance,
                          const std::optional<AbsoluteMeasurement>& absolute = std::nullopt,
                          const std::optional<GravityMeasurement>& gravity = std::nullopt,
                          const std::optional<HeightMeasurement>& height = std::nullopt);

  // Late measurements for a keyframe still in the window (e.g. the localizer's latency), each
  // for `key`. Throws std::out_of_range for a key that is not a keyframe in the window.
  SmootherUpdate addMeasurements(Key key, std::vector<UnaryMeasurement> measurements);
  SmootherUpdate addAbsolute(Key key, const AbsoluteMeasurement& absolute);

  bool initialized() const { return !window_.empty(); }
  const SmootherConfig& config() const { return config_; }
  Key lastKey() const;
  // Latest frame (keyframe or not) and its covariance.
  Pose3 currentPose() const;
  Matrix6d currentCovariance() const;
  // The window itself: estimates, marginals, its graph and the drive's.
  const SlidingWindowSmoother& window() const { return window_; }

 private:
  void requireInitialized(const char* call) const;
  // The newest keyframe's estimate and marginal carried on by `since` (odometry after it).
  PoseWithCovariance fromNewestKeyframe(const PoseWithCovariance& since) const;

  SmootherConfig config_;
  SlidingWindowSmoother window_;
  KeyframeSelector selector_;
  Key last_key_ = 0;
};

}  // namespace pidloc
