#pragma once
// SlidingWindowSmoother: a fixed-lag smoother over 6-DoF poses, in the shape of GTSAM's
// FixedLagSmoother: one entry point, update(new factors, new values, timestamps),
//
//   const UpdateResult result = window.update(std::move(factors), values, timestamps);
//
// which adds poses with their initial values, relative factors (odometry) between them and unary
// measurements on them (smoother_factors.h: fixes, gravity, height, priors, or a factor type of
// the user's own), re-solves the window with Ceres and marginalizes what left it. Which frames
// become poses is the caller's choice (KeyframeSmoother does it for a frame-rate front end).
//
// The window keeps the newest `window_size` poses and, when lag_s > 0, none older than lag_s
// before the newest timestamp. A pose that leaves is eliminated with every factor on it into a
// MarginalizationPrior whose linearization point stays fixed (VINS, GTSAM's fixed-lag
// smoothers).
//
// Gating. Each unary measurement is tested before it enters, against the prediction of its
// pose (innovation_gate.h, with the measurement's own GatePolicy): for a pose already in the
// window, its estimate and window marginal covariance; for a new one, its initial value and the
// covariance carried to it through the first relative factor that reaches it (from a pose of
// the window or an earlier new one: compose() of pose_propagation.h). Rejections are counted per
// stream, and after a streak of max_consecutive_rejections the next one is let through.
//
// After each update the newest pose's marginal covariance is taken from the window's
// Gauss-Newton Hessian (robust weights included).
//
// Every call validates all of its input before it changes anything: a bad call throws
// std::invalid_argument and leaves the smoother as it was.

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/types.h>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/backend/pose_graph.h"
#include "pidloc/backend/smoother_factors.h"
#include "pidloc/factors/marginalization_prior.h"
#include "pidloc/factors/pose_manifold.h"
#include "pidloc/factors/relative_pose_factor.h"

namespace pidloc {

struct WindowConfig {
  int window_size = 20;  // poses kept in the optimization
  double lag_s = 0.0;    // > 0: poses older than this before the newest leave too (timestamps)
  int max_iterations = 10;
  // Measured with bench/smoother_benchmark (2-core machine, ms per update, dense / sparse):
  // N=10 0.26 / 0.21, N=20 0.72 / 0.37, N=40 14 / 0.72, N=80 63 / 1.4. The window is a chain,
  // so SuiteSparse's sparse normal Cholesky wins at every size.
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  int num_threads = 1;
};

// New poses' initial values and their timestamps (seconds; needed when lag_s > 0).
using NewValues = std::map<Key, Pose3>;
using KeyTimestamps = std::map<Key, double>;

// The gate's verdict on one unary measurement of an update, in the order they were given.
struct UnaryDecision {
  Key key = 0;
  std::string stream;
  GateDecision decision = GateDecision::kNone;
  double mahalanobis_squared = 0.0;  // the gate statistic (0 for an ungated measurement)
};

// What one update did, as GTSAM's ISAM2Result and FixedLagSmoother::Result report it: the gate's
// decisions, the poses marginalized, and the window's solve (from its ceres::Solver::Summary;
// costs are Ceres', 1/2 sum rho(|r|^2), robust losses applied). An update that adds nothing runs
// no solve and reports zero iterations, zero costs and converged = false.
struct UpdateResult {
  std::vector<UnaryDecision> unaries;
  std::vector<Key> marginalized;  // poses that left the window in this update
  int iterations = 0;             // the solver's iterations (Ceres' iteration 0 not counted)
  double initial_cost = 0.0;      // at the values before the solve: new poses at their inputs
  double final_cost = 0.0;
  // Ceres stopped on one of its convergence tolerances, not on max_iterations or a failure.
  bool converged = false;
};

class SlidingWindowSmoother {
 public:
  // Throws std::invalid_argument for a window size < 1, a negative lag or bad solver settings.
  explicit SlidingWindowSmoother(const WindowConfig& config = {});
  ~SlidingWindowSmoother();
  SlidingWindowSmoother(const SlidingWindowSmoother&) = delete;
  SlidingWindowSmoother& operator=(const SlidingWindowSmoother&) = delete;
  // Moving keeps the poses' storage (map nodes), so the factors' block pointers stay valid.
  SlidingWindowSmoother(SlidingWindowSmoother&&) = default;
  SlidingWindowSmoother& operator=(SlidingWindowSmoother&&) = default;

  // New keys must be greater than every key in the window and each must be reached by a
  // relative factor from the window or from a smaller new key; only the first key of an empty
  // window is exempt (give it an ungated prior). Factors may name keys in the window or new
  // ones. A gated measurement needs a prediction, so its key must be in the window or reached.
  UpdateResult update(NewFactors factors, const NewValues& values = {},
                      const KeyTimestamps& timestamps = {});

  const WindowConfig& config() const { return config_; }
  bool empty() const { return window_.empty(); }
  // The newest pose (throws std::logic_error when empty).
  Key newestKey() const;
  // A pose in the window, and its marginal covariance (lie.h tangent). Throw std::out_of_range
  // for any other key.
  Pose3 estimate(Key key) const;
  Matrix6d marginalCovariance(Key key) const;
  std::vector<Key> windowKeys() const;
  // Every pose so far: the estimate it left the window with, or its current one.
  std::map<Key, Pose3> trajectory() const;
  // The window as a pose graph: its poses, factors and the marginalization prior (as a 6-DoF
  // prior edge when it is a full-rank prior on one pose, as it is for a chain).
  PoseGraph windowGraph() const;
  // The whole drive as a pose graph: every pose at its estimate (as it left the window, or its
  // current one) with every accepted factor and no marginalization, the batch problem over the
  // same factors (`pidloc run` writes it as graph.g2o).
  PoseGraph driveGraph() const;

 private:
  struct Pose {
    Key key = 0;
    double timestamp = 0.0;
    std::array<double, kPoseAmbientSize> x{};
    std::vector<UnaryMeasurement> unaries;  // accepted
  };
  struct Relative {
    RelativeEdge edge;
    std::unique_ptr<RelativePoseFactor> factor;
  };
  struct Prediction {
    Pose3 pose;
    Matrix6d covariance;
  };

  void validate(const NewFactors& factors, const NewValues& values,
                const KeyTimestamps& timestamps) const;
  std::map<Key, Prediction> predict(const NewFactors& factors, const NewValues& values) const;
  GateDecision gate(const UnaryMeasurement& measurement, const Prediction& prediction,
                    double* mahalanobis_squared);
  bool leaves(const Pose& oldest) const;
  std::vector<double*> buildProblem(ceres::Problem* problem) const;
  double* parameters(Key key) const;
  ceres::Solver::Summary optimize();
  void marginalizeOldest();
  void appendPose(const Pose& pose, PoseGraph* graph) const;
  Matrix6d windowMarginal(Key key) const;
  const Pose& pose(Key key) const;

  WindowConfig config_;
  std::unique_ptr<PoseManifold> manifold_;
  std::map<Key, Pose> window_;
  std::vector<Relative> relatives_;  // between poses of the window
  std::unique_ptr<MarginalizationPrior> marginal_prior_;
  PoseGraph marginalized_;  // the factors of the poses that left the window (driveGraph())
  Matrix6d newest_covariance_ = Matrix6d::Zero();
  std::map<std::string, int> rejection_streaks_;
};

}  // namespace pidloc
