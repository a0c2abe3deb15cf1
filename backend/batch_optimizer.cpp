#include "pidloc/backend/batch_optimizer.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <array>
#include <memory>

#include "pidloc/backend/solve.h"
#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/chi_square.h"
#include "pidloc/factors/gravity_factor.h"
#include "pidloc/factors/height_factor.h"
#include "pidloc/factors/prior_factor.h"
#include "pidloc/factors/relative_pose_factor.h"

namespace pidloc {
namespace {

struct BatchProblem {
  std::map<Key, std::array<double, kPoseAmbientSize>> values;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<const AbsolutePoseFactor*> absolute;  // index-aligned with graph.absolutes
};

ceres::Solver::Summary solve(const PoseGraph& graph, const std::vector<bool>& use_absolute,
                             const BatchOptions& options, BatchProblem* state) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  PoseManifold manifold;
  for (auto& [key, x] : state->values) {
    problem.AddParameterBlock(x.data(), kPoseAmbientSize, &manifold);
    if (graph.fixed.count(key)) problem.SetParameterBlockConstant(x.data());
  }
  for (const RelativeEdge& e : graph.relatives) {
    state->costs.push_back(std::make_unique<RelativePoseFactor>(e.measured, e.covariance));
    problem.AddResidualBlock(state->costs.back().get(), nullptr, state->values[e.from].data(),
                             state->values[e.to].data());
  }
  for (const PriorEdge& e : graph.priors) {
    state->costs.push_back(std::make_unique<PriorFactor>(e.measured, e.covariance));
    problem.AddResidualBlock(state->costs.back().get(), nullptr, state->values[e.key].data());
  }
  const auto addRobust = [&](auto factor, Key key) {
    state->losses.push_back(factor->noiseModel().makeCeresLoss());
    problem.AddResidualBlock(factor.get(), state->losses.back().get(), state->values[key].data());
    state->costs.push_back(std::move(factor));
  };
  for (const GravityEdge& e : graph.gravities) {
    addRobust(std::make_unique<GravityFactor>(
                  e.up, RobustNoise<2>(GaussianNoise<2>::fromCovariance(e.covariance),
                                       options.gravity_loss)),
              e.key);
  }
  for (const HeightEdge& e : graph.heights) {
    addRobust(
        std::make_unique<HeightFactor>(e.terrain, e.body_height, e.sigma_m, options.height_loss),
        e.key);
  }
  state->absolute.assign(graph.absolutes.size(), nullptr);
  for (size_t i = 0; i < graph.absolutes.size(); ++i) {
    const AbsoluteEdge& e = graph.absolutes[i];
    auto factor = std::make_unique<AbsolutePoseFactor>(
        e.measured,
        RobustNoise<3>(GaussianNoise3::fromCovariance(e.covariance), options.absolute_loss));
    state->absolute[i] = factor.get();
    if (use_absolute[i]) {
      state->losses.push_back(factor->noiseModel().makeCeresLoss());
      problem.AddResidualBlock(factor.get(), state->losses.back().get(),
                               state->values[e.key].data());
    }
    state->costs.push_back(std::move(factor));
  }
  return solveQuietly(&problem, options.linear_solver, options.max_iterations, options.num_threads);
}

}  // namespace

BatchResult optimizeBatch(const PoseGraph& graph, const BatchOptions& options) {
  validatePoseGraph(graph);
  BatchProblem state;
  for (const auto& [key, pose] : graph.poses) poseToParameters(pose, state.values[key].data());

  std::vector<bool> use_absolute(graph.absolutes.size(), true);
  ceres::Solver::Summary summary = solve(graph, use_absolute, options, &state);
  BatchResult result;
  result.initial_cost = summary.initial_cost;
  result.iterations = summary.iterations.size();
  if (options.gate_confidence > 0.0 && !graph.absolutes.empty()) {
    const ChiSquareGate gate(3, options.gate_confidence);
    for (size_t i = 0; i < graph.absolutes.size(); ++i) {
      const Pose3 x = poseFromParameters(state.values[graph.absolutes[i].key].data());
      const Eigen::Vector3d e = state.absolute[i]->error(x);
      use_absolute[i] =
          gate.accepts(state.absolute[i]->noiseModel().gaussian().mahalanobisSquared(e));
      if (!use_absolute[i]) ++result.absolute_rejected;
    }
    if (result.absolute_rejected > 0) {
      summary = solve(graph, use_absolute, options, &state);
      result.iterations += summary.iterations.size();
    }
  }
  result.absolute_used = static_cast<int>(graph.absolutes.size()) - result.absolute_rejected;
  result.final_cost = summary.final_cost;
  result.usable = summary.IsSolutionUsable();
  for (const auto& [key, x] : state.values) result.poses[key] = poseFromParameters(x.data());
  return result;
}

}  // namespace pidloc
