#pragma once
// SlidingWindowSmoother: fixed-lag fusion of odometry with absolute (x, y, yaw) fixes.
//
// Frames arrive with their odometry from the previous frame. A frame becomes a keyframe when the
// motion since the last keyframe exceeds a distance or angle threshold, or when it carries an
// absolute fix (config.keyframe_on_absolute). Odometry between keyframes is chained with its
// covariance (pose_propagation.h) into one RelativePoseFactor. The window holds the newest
// `window_size` keyframes; the oldest is then eliminated into a MarginalizationPrior whose
// linearization point stays fixed (VINS, GTSAM's fixed-lag smoothers).
//
// Gravity measurements (GravityFactor: the up direction in the body frame, from the
// accelerometers) hold roll and pitch, which odometry lets drift and the fixes cannot see. They
// are robust (config.gravity_loss) and gated the same way with chi-square(2), with their own
// count of consecutive rejections.
//
// Height measurements (HeightFactor: the body a known height above a DEM's terrain plane) hold z
// the same way, with chi-square(1).
//
// Absolute fixes are robust (config.absolute_loss) and gated: with the predicted pose and its
// covariance P, innovation e and Jacobian H of the AbsolutePoseFactor, S = H P H^T + R and the
// fix is rejected when e^T S^-1 e exceeds the chi-square(3) quantile at gate_confidence. After
// max_consecutive_rejections rejections in a row the next fix is let through (robust loss still
// on): a long rejection streak means the estimate, not the fixes, has gone wrong.
//
// After each keyframe the window is re-solved with Ceres and the newest keyframe's marginal
// covariance is taken from the window's Gauss-Newton Hessian (robust weights included).
//
// Every public call validates all of its input before it changes anything: a bad call throws
// and leaves the smoother as it was.

#include <ceres/types.h>

#include <array>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "pidloc/backend/pose_graph.h"
#include "pidloc/backend/pose_propagation.h"
#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/gravity_factor.h"
#include "pidloc/factors/height_factor.h"
#include "pidloc/factors/m_estimator.h"
#include "pidloc/factors/marginalization_prior.h"
#include "pidloc/factors/prior_factor.h"
#include "pidloc/factors/relative_pose_factor.h"

namespace pidloc {

struct SmootherConfig {
  int window_size = 20;              // keyframes kept in the optimization
  double keyframe_distance_m = 1.0;  // new keyframe after this much translation ...
  double keyframe_angle_deg = 10.0;  // ... or this much rotation since the last one
  bool keyframe_on_absolute = true;  // a frame with a fix, a gravity or a height measurement
                                     // always becomes a keyframe (else it is dropped)
  MEstimator absolute_loss = MEstimator::huber();
  double gate_confidence = 0.99;  // chi-square(3) gate on fixes; <= 0 disables it
  int max_consecutive_rejections = 5;
  MEstimator gravity_loss = MEstimator::huber();
  // Gravity readings come every few seconds and are rarely wrong; a rejected one more often
  // means the window's tilt has gone off (odometry's rotation in a slow turn), so the streak is
  // short.
  int max_consecutive_gravity_rejections = 1;
  MEstimator height_loss = MEstimator::huber();
  int max_consecutive_height_rejections = 1;  // as for gravity
  int max_iterations = 10;
  // Measured with bench/smoother_benchmark (2-core machine, ms per update, dense / sparse):
  // N=10 0.26 / 0.21, N=20 0.72 / 0.37, N=40 14 / 0.72, N=80 63 / 1.4. The window is a chain,
  // so SuiteSparse's sparse normal Cholesky wins at every size.
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  int num_threads = 1;
};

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

enum class AbsoluteDecision { kNone, kAccepted, kRejectedByGate, kNotKeyframe };

struct SmootherUpdate {
  bool keyframe = false;
  AbsoluteDecision gravity = AbsoluteDecision::kNone;  // of a gravity measurement, when one came
  AbsoluteDecision height = AbsoluteDecision::kNone;   // of a height measurement, likewise
  AbsoluteDecision absolute = AbsoluteDecision::kNone;
  double absolute_mahalanobis_squared = 0.0;  // gate statistic, when a fix came
  Pose3 pose = Pose3::Identity();             // estimate of the frame just added
  Matrix6d covariance = Matrix6d::Zero();     // its marginal covariance (lie.h tangent)
};

class SlidingWindowSmoother {
 public:
  // Throws std::invalid_argument for a window size < 1 or negative thresholds.
  explicit SlidingWindowSmoother(const SmootherConfig& config = {});
  ~SlidingWindowSmoother();
  SlidingWindowSmoother(const SlidingWindowSmoother&) = delete;
  SlidingWindowSmoother& operator=(const SlidingWindowSmoother&) = delete;
  // Moving keeps the keyframe storage (map nodes), so the factors' block pointers stay valid.
  SlidingWindowSmoother(SlidingWindowSmoother&&) = default;
  SlidingWindowSmoother& operator=(SlidingWindowSmoother&&) = default;

  // The first keyframe, from one prior. Throws if already initialized or on bad input.
  void initialize(Key key, const Pose3& pose, const Matrix6d& covariance);

  // A new frame: `odometry` = T_previous^-1 T_key with its covariance (RelativePoseFactor's
  // convention), and optionally a fix, a gravity and a height measurement taken at this frame.
  // Keys must increase.
  SmootherUpdate addFrame(Key key, const Pose3& odometry, const Matrix6d& odometry_covariance,
                          const std::optional<AbsoluteMeasurement>& absolute = std::nullopt,
                          const std::optional<GravityMeasurement>& gravity = std::nullopt,
                          const std::optional<HeightMeasurement>& height = std::nullopt);

  // A late fix for a keyframe still in the window (e.g. the localizer's latency). Throws
  // std::out_of_range for a key that is not a keyframe in the window.
  SmootherUpdate addAbsolute(Key key, const AbsoluteMeasurement& absolute);

  bool initialized() const { return !window_.empty(); }
  const SmootherConfig& config() const { return config_; }
  Key lastKey() const;
  // Latest frame (keyframe or not) and its covariance.
  Pose3 currentPose() const;
  Matrix6d currentCovariance() const;
  // A keyframe in the window. Throw std::out_of_range for any other key.
  Pose3 estimate(Key key) const;
  Matrix6d marginalCovariance(Key key) const;
  std::vector<Key> windowKeys() const;
  // Every keyframe so far: the estimate it left the window with, or its current one.
  std::map<Key, Pose3> trajectory() const;
  // The window as a pose graph (marginalization prior as a 6-DoF prior edge). PoseGraph has no
  // gravity or height edge (nor has g2o a standard one): those factors are left out.
  PoseGraph windowGraph() const;
  // The whole drive as a pose graph: every keyframe since initialize() at its estimate (as it
  // left the window, or its current one), the initial prior, every odometry edge between
  // consecutive keyframes and every accepted fix, with no marginalization: the batch problem
  // over the same factors (`pidloc run` writes it as graph.g2o). Gravity and height are left out
  // as in windowGraph().
  PoseGraph driveGraph() const;

 private:
  struct AbsoluteEntry {
    std::unique_ptr<AbsolutePoseFactor> factor;
    std::unique_ptr<ceres::LossFunction> loss;
    Eigen::Matrix3d covariance;
  };
  template <typename Factor>
  struct UnaryEntry {
    std::unique_ptr<Factor> factor;
    std::unique_ptr<ceres::LossFunction> loss;
  };
  using GravityEntry = UnaryEntry<GravityFactor>;
  using HeightEntry = UnaryEntry<HeightFactor>;
  template <typename Factor, typename... Args>
  static UnaryEntry<Factor> makeUnary(Args&&... args) {
    UnaryEntry<Factor> entry;
    entry.factor = std::make_unique<Factor>(std::forward<Args>(args)...);  // validates
    entry.loss = entry.factor->noiseModel().makeCeresLoss();
    return entry;
  }
  struct Keyframe {
    Key key = 0;
    std::array<double, kPoseAmbientSize> x{};
    std::unique_ptr<PriorFactor> prior;            // the initial prior only
    std::unique_ptr<RelativePoseFactor> odometry;  // from the previous keyframe
    Matrix6d odometry_covariance = Matrix6d::Identity();
    std::vector<AbsoluteEntry> absolutes;
    std::optional<GravityEntry> gravity;
    std::optional<HeightEntry> height;
  };
  struct Gated {
    AbsoluteDecision decision = AbsoluteDecision::kNone;
    double mahalanobis_squared = 0.0;
  };

  // The innovation test for a unary factor with error e, Jacobian H and noise covariance R at
  // the predicted pose; `consecutive` is that kind of measurement's rejection streak, and after
  // `max_streak` rejections the next one is let through.
  template <typename Factor>
  Gated gate(const Factor& factor, const Pose3& predicted, const Matrix6d& predicted_covariance,
             int max_streak, int* consecutive) const;
  // Gates a gravity or height entry against the prediction and, when accepted, moves it into
  // the keyframe's `slot`; returns the decision.
  template <typename Factor>
  AbsoluteDecision admit(std::optional<UnaryEntry<Factor>>* entry,
                         const PoseWithCovariance& predicted, int max_streak, int* consecutive,
                         std::optional<UnaryEntry<Factor>>* slot) const;
  AbsoluteEntry makeAbsolute(const AbsoluteMeasurement& absolute) const;
  void optimize();
  void marginalizeOldest();
  void appendKeyframe(const Keyframe& kf, const Keyframe* previous, PoseGraph* graph) const;
  void appendWindow(PoseGraph* graph) const;
  Matrix6d windowMarginal(Key key) const;
  const Keyframe& keyframe(Key key) const;

  SmootherConfig config_;
  std::unique_ptr<PoseManifold> manifold_;
  std::map<Key, Keyframe> window_;
  std::unique_ptr<MarginalizationPrior> marginal_prior_;
  PoseGraph marginalized_;  // the factors of the keyframes that left the window (driveGraph())
  std::map<Key, Pose3> history_;
  Key last_key_ = 0;
  PoseWithCovariance since_keyframe_;  // odometry chained since the newest keyframe
  Matrix6d newest_covariance_ = Matrix6d::Zero();
  int consecutive_rejections_ = 0;
  int consecutive_gravity_rejections_ = 0;
  int consecutive_height_rejections_ = 0;
};

}  // namespace pidloc
