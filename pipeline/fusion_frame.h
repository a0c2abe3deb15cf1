#pragma once
// What `pidloc run` reports of each frame: pure output, assembled once the window has taken the
// frame (cross_view_fusion.h). Each measurement source writes its own record into it
// (measurement_source.h); run_report.h turns the records into CSV and JSON.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/pipeline/gravity_estimator.h"
#include "pidloc/pipeline/odometry_check.h"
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

enum class GapKind { kNone, kScan, kImage, kMap, kView, kTime };
const char* gapName(GapKind kind);  // "", "scan", "image", "map", "view", "time"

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
  // Every measurement the window was given at this frame and its decision, in the order the
  // sources gave them: the records below say what each was, this list holds them all, a
  // measurement type of the user's own included.
  std::vector<UnaryDecision> decisions;
  std::optional<FixAttempt> fix;          // the tracker's, while it has lock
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

}  // namespace pidloc
