#pragma once
// Offline smoothing: the whole trajectory as one pose graph (every odometry, prior and absolute
// edge), solved by Ceres with a sparse Cholesky factorization.
//
// Absolute fixes are robust (options.absolute_loss) and gated in two passes: solve, drop every
// fix whose whitened residual exceeds the chi-square(3) quantile at gate_confidence, solve again.
// (A batch has no causal prediction to gate against; the first robust solve plays that part.)
// Gravity and height edges are robust (options.gravity_loss, height_loss) and not gated. Without
// them, z, roll and pitch are observed by priors and odometry only: give the graph a prior, or
// hold one of its poses fixed (PoseGraph::fixed).

#include <ceres/types.h>

#include "pidloc/backend/pose_graph.h"
#include "pidloc/factors/m_estimator.h"

namespace pidloc {

struct BatchOptions {
  MEstimator absolute_loss = MEstimator::huber();
  double gate_confidence = 0.99;  // <= 0: no gate
  MEstimator gravity_loss = MEstimator::huber();
  MEstimator height_loss = MEstimator::huber();
  int max_iterations = 50;
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  int num_threads = 1;
};

struct BatchResult {
  std::map<Key, Pose3> poses;
  int absolute_used = 0;
  int absolute_rejected = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;
  bool usable = false;  // Ceres' Summary::IsSolutionUsable()
};

// `graph.poses` is the initial guess. Throws std::invalid_argument for an invalid graph.
BatchResult optimizeBatch(const PoseGraph& graph, const BatchOptions& options = {});

}  // namespace pidloc
