#include "pidloc/backend/sliding_window_smoother.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "pidloc/backend/pose_propagation.h"
#include "pidloc/backend/solve.h"
#include "pidloc/factors/chi_square.h"
#include "pidloc/factors/marginal_covariance.h"

namespace pidloc {
namespace {

ceres::Problem::Options problemOptions() {
  // The smoother owns every cost, loss and manifold; the Problem is rebuilt each update, which
  // for a few dozen residual blocks costs microseconds and keeps the bookkeeping trivial.
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SlidingWindowSmoother: " + what);
}

std::string keyName(Key key) {
  return "key " + std::to_string(key);
}

}  // namespace

SlidingWindowSmoother::SlidingWindowSmoother(const WindowConfig& config)
    : config_(config), manifold_(std::make_unique<PoseManifold>()) {
  require(config.window_size >= 1,
          "window_size must be >= 1, got " + std::to_string(config.window_size));
  require(std::isfinite(config.lag_s) && config.lag_s >= 0.0, "lag_s must be finite and >= 0");
  require(config.max_iterations >= 1, "max_iterations must be >= 1");
  require(config.num_threads >= 1, "num_threads must be >= 1");
}

SlidingWindowSmoother::~SlidingWindowSmoother() = default;

void SlidingWindowSmoother::validate(const NewFactors& factors, const NewValues& values,
                                     const KeyTimestamps& timestamps) const {
  if (window_.empty()) {
    require(!values.empty() || (factors.relatives.empty() && factors.unaries.empty()),
            "the window is empty: the first update must give its poses' values");
  }
  for (const auto& [key, value] : values) {
    require(window_.empty() || key > newestKey(),
            "new " + keyName(key) + " must be greater than the newest key in the window, " +
                std::to_string(window_.empty() ? 0 : newestKey()));
    validatePose(value, ("SlidingWindowSmoother: value of " + keyName(key)).c_str());
  }
  const auto known = [&](Key key) { return window_.count(key) > 0 || values.count(key) > 0; };
  for (std::size_t i = 0; i < factors.relatives.size(); ++i) {
    const RelativeEdge& e = factors.relatives[i];
    const std::string name = "relative factor " + std::to_string(i);
    require(known(e.from) && known(e.to), name + " names " +
                                              keyName(known(e.from) ? e.to : e.from) +
                                              ", which is neither in the window nor a new value");
    require(e.from != e.to, name + " joins " + keyName(e.from) + " to itself");
    validatePose(e.measured, ("SlidingWindowSmoother: " + name + " measurement").c_str());
    validateCovariance(e.covariance, ("SlidingWindowSmoother: " + name + " covariance").c_str());
  }
  // Every new pose is reached from the window (or the first of an empty one).
  std::set<Key> reached;
  for (const auto& [key, value] : values) {
    const bool first = window_.empty() && key == values.begin()->first;
    const bool from_known =
        std::any_of(factors.relatives.begin(), factors.relatives.end(), [&](const RelativeEdge& e) {
          return e.to == key && (window_.count(e.from) > 0 || reached.count(e.from) > 0);
        });
    require(first || from_known, "new " + keyName(key) +
                                     " has no relative factor from a pose in the window or an "
                                     "earlier new pose");
    if (from_known) reached.insert(key);
  }
  for (std::size_t i = 0; i < factors.unaries.size(); ++i) {
    const UnaryMeasurement& u = factors.unaries[i];
    const std::string name =
        "unary measurement " + std::to_string(i) + " (" + u.gate().stream + ")";
    require(known(u.key()),
            name + " names " + keyName(u.key()) + ", which is neither in the window nor new");
    require(!u.gate().gated() || window_.count(u.key()) > 0 || reached.count(u.key()) > 0,
            name + " is gated but " + keyName(u.key()) +
                " has no prediction (the first pose of an empty window): give it ungated");
  }
  double previous = window_.empty() ? -INFINITY : window_.rbegin()->second.timestamp;
  for (const auto& [key, t] : timestamps) {
    require(values.count(key) > 0, "timestamp for " + keyName(key) + ", which is not new");
    require(std::isfinite(t) && t >= previous,
            "timestamp of " + keyName(key) + " must be finite and not before the one before it");
    previous = t;
  }
  if (config_.lag_s > 0.0) {
    for (const auto& [key, value] : values) {
      require(timestamps.count(key) > 0, "lag_s > 0 needs a timestamp for new " + keyName(key));
    }
  }
}

std::map<Key, SlidingWindowSmoother::Prediction> SlidingWindowSmoother::predict(
    const NewFactors& factors, const NewValues& values) const {
  std::map<Key, Prediction> predicted;
  // A pose of the window is predicted by its estimate and window marginal, each taken once.
  const auto known = [&](Key key) -> std::optional<Prediction> {
    if (const auto it = predicted.find(key); it != predicted.end()) return it->second;
    if (!window_.count(key)) return std::nullopt;
    return predicted[key] = Prediction{estimate(key), marginalCovariance(key)};
  };
  for (const auto& [key, value] : values) {
    for (const RelativeEdge& e : factors.relatives) {
      if (e.to != key) continue;
      const std::optional<Prediction> from = known(e.from);
      if (!from) continue;
      // The caller's value is the prediction; the covariance is carried through the edge.
      predicted[key] = {
          value, compose({from->pose, from->covariance}, {e.measured, e.covariance}).covariance};
      break;
    }
  }
  for (const UnaryMeasurement& u : factors.unaries) known(u.key());
  return predicted;
}

GateDecision SlidingWindowSmoother::gate(const UnaryMeasurement& measurement,
                                         const Prediction& prediction,
                                         double* mahalanobis_squared) {
  const Innovation innovation = measurement.innovation(prediction.pose, prediction.covariance);
  *mahalanobis_squared = innovation.mahalanobis_squared;
  const GatePolicy& policy = measurement.gate();
  if (!policy.gated()) return GateDecision::kAccepted;
  int& streak = rejection_streaks_[policy.stream];
  if (ChiSquareGate(innovation.dof, policy.confidence).accepts(*mahalanobis_squared)) {
    streak = 0;
    return GateDecision::kAccepted;
  }
  if (streak >= policy.max_consecutive_rejections) {
    streak = 0;  // let one through: the streak says the estimate is off
    return GateDecision::kAccepted;
  }
  ++streak;
  return GateDecision::kRejectedByGate;
}

UpdateResult SlidingWindowSmoother::update(NewFactors factors, const NewValues& values,
                                           const KeyTimestamps& timestamps) {
  validate(factors, values, timestamps);
  // Everything below only runs on valid input.
  const std::map<Key, Prediction> predicted = predict(factors, values);
  UpdateResult result;
  std::vector<bool> accepted(factors.unaries.size(), false);
  for (std::size_t i = 0; i < factors.unaries.size(); ++i) {
    const UnaryMeasurement& u = factors.unaries[i];
    UnaryDecision d{u.key(), u.gate().stream, GateDecision::kAccepted, 0.0};
    const auto it = predicted.find(u.key());
    if (it != predicted.end()) d.decision = gate(u, it->second, &d.mahalanobis_squared);
    accepted[i] = d.decision == GateDecision::kAccepted;
    result.unaries.push_back(std::move(d));
  }

  for (const auto& [key, value] : values) {
    Pose& p = window_[key];
    p.key = key;
    p.timestamp = timestamps.count(key) ? timestamps.at(key) : 0.0;
    poseToParameters(value, p.x.data());
  }
  for (const RelativeEdge& e : factors.relatives) {
    relatives_.push_back({e, std::make_unique<RelativePoseFactor>(e.measured, e.covariance)});
  }
  bool changed = !values.empty() || !factors.relatives.empty();
  for (std::size_t i = 0; i < factors.unaries.size(); ++i) {
    if (!accepted[i]) continue;
    window_.at(factors.unaries[i].key()).unaries.push_back(std::move(factors.unaries[i]));
    changed = true;
  }
  if (!changed) return result;
  const ceres::Solver::Summary summary = optimize();
  // Ceres' iterations begin with iteration 0, the evaluation at the initial values.
  result.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  while (window_.size() > 1 && leaves(window_.begin()->second)) {
    result.marginalized.push_back(window_.begin()->first);
    marginalizeOldest();
  }
  return result;
}

bool SlidingWindowSmoother::leaves(const Pose& oldest) const {
  if (static_cast<int>(window_.size()) > config_.window_size) return true;
  return config_.lag_s > 0.0 &&
         oldest.timestamp < window_.rbegin()->second.timestamp - config_.lag_s;
}

// The window's residual blocks: every pose's unaries, the relatives and the marginalization
// prior. Returns the pose blocks in key order.
std::vector<double*> SlidingWindowSmoother::buildProblem(ceres::Problem* problem) const {
  std::vector<double*> blocks;
  for (const auto& [key, p] : window_) {
    double* x = const_cast<double*>(p.x.data());
    problem->AddParameterBlock(x, kPoseAmbientSize, manifold_.get());
    blocks.push_back(x);
    for (const UnaryMeasurement& u : p.unaries) problem->AddResidualBlock(u.cost(), u.loss(), x);
  }
  for (const Relative& r : relatives_) {
    problem->AddResidualBlock(r.factor.get(), nullptr, parameters(r.edge.from),
                              parameters(r.edge.to));
  }
  if (marginal_prior_) {
    problem->AddResidualBlock(marginal_prior_.get(), nullptr, marginal_prior_->keptValues());
  }
  return blocks;
}

double* SlidingWindowSmoother::parameters(Key key) const {
  return const_cast<double*>(window_.at(key).x.data());
}

ceres::Solver::Summary SlidingWindowSmoother::optimize() {
  ceres::Problem problem(problemOptions());
  const std::vector<double*> blocks = buildProblem(&problem);
  ceres::Solver::Summary summary =
      solveQuietly(&problem, config_.linear_solver, config_.max_iterations, config_.num_threads);
  newest_covariance_ = poseMarginalCovariance(&problem, blocks, blocks.size() - 1);
  return summary;
}

Matrix6d SlidingWindowSmoother::windowMarginal(Key key) const {
  ceres::Problem problem(problemOptions());
  const std::vector<double*> blocks = buildProblem(&problem);
  const auto it = window_.find(key);
  return poseMarginalCovariance(&problem, blocks, std::distance(window_.begin(), it));
}

// Eliminates the oldest pose with every factor on it (its unaries, the relatives that touch it)
// and the previous marginalization prior into one new prior on the poses they join.
void SlidingWindowSmoother::marginalizeOldest() {
  Pose& oldest = window_.begin()->second;
  std::vector<MarginalizationResidual> residuals;
  std::set<double*> touched = {oldest.x.data()};
  for (const UnaryMeasurement& u : oldest.unaries) {
    residuals.push_back({u.cost(), u.loss(), {oldest.x.data()}});
  }
  const auto touches = [&](const Relative& r) {
    return r.edge.from == oldest.key || r.edge.to == oldest.key;
  };
  for (const Relative& r : relatives_) {
    if (!touches(r)) continue;
    residuals.push_back(
        {r.factor.get(), nullptr, {parameters(r.edge.from), parameters(r.edge.to)}});
    touched.insert(parameters(r.edge.from));
    touched.insert(parameters(r.edge.to));
  }
  if (marginal_prior_) {
    residuals.push_back({marginal_prior_.get(), nullptr, marginal_prior_->keptValues()});
    for (double* x : marginal_prior_->keptValues()) touched.insert(x);
  }
  std::vector<MarginalizationBlock> blocks;
  for (auto& [key, p] : window_) {
    if (touched.count(p.x.data()))
      blocks.push_back({p.x.data(), kPoseAmbientSize, manifold_.get()});
  }
  std::unique_ptr<MarginalizationPrior> prior =
      MarginalizationPrior::create(blocks, residuals, {oldest.x.data()});

  appendPose(oldest, &marginalized_);
  for (const Relative& r : relatives_) {
    if (touches(r)) marginalized_.relatives.push_back(r.edge);
  }
  relatives_.erase(std::remove_if(relatives_.begin(), relatives_.end(), touches), relatives_.end());
  marginal_prior_ = std::move(prior);
  window_.erase(window_.begin());
}

const SlidingWindowSmoother::Pose& SlidingWindowSmoother::pose(Key key) const {
  const auto it = window_.find(key);
  if (it == window_.end()) {
    throw std::out_of_range("SlidingWindowSmoother: " + keyName(key) + " is not in the window");
  }
  return it->second;
}

Key SlidingWindowSmoother::newestKey() const {
  if (window_.empty()) throw std::logic_error("SlidingWindowSmoother: the window is empty");
  return window_.rbegin()->first;
}

Pose3 SlidingWindowSmoother::estimate(Key key) const {
  return poseFromParameters(pose(key).x.data());
}

Matrix6d SlidingWindowSmoother::marginalCovariance(Key key) const {
  pose(key);  // throws for a key not in the window
  if (key == newestKey()) return newest_covariance_;
  return windowMarginal(key);
}

std::vector<Key> SlidingWindowSmoother::windowKeys() const {
  std::vector<Key> keys;
  for (const auto& [key, p] : window_) keys.push_back(key);
  return keys;
}

std::map<Key, Pose3> SlidingWindowSmoother::trajectory() const {
  std::map<Key, Pose3> out = marginalized_.poses;
  for (const auto& [key, p] : window_) out[key] = poseFromParameters(p.x.data());
  return out;
}

void SlidingWindowSmoother::appendPose(const Pose& p, PoseGraph* graph) const {
  graph->poses[p.key] = poseFromParameters(p.x.data());
  for (const UnaryMeasurement& u : p.unaries) u.appendTo(graph);
}

PoseGraph SlidingWindowSmoother::driveGraph() const {
  PoseGraph graph = marginalized_;
  for (const auto& [key, p] : window_) appendPose(p, &graph);
  for (const Relative& r : relatives_) graph.relatives.push_back(r.edge);
  return graph;
}

PoseGraph SlidingWindowSmoother::windowGraph() const {
  PoseGraph graph;
  for (const auto& [key, p] : window_) appendPose(p, &graph);
  for (const Relative& r : relatives_) graph.relatives.push_back(r.edge);
  // A full-rank prior on one pose is exactly a Gaussian prior edge: its minimum
  // x0 [+] (-J^-1 r0) with information J^T J.
  if (marginal_prior_ && marginal_prior_->keptBlocks().size() == 1 &&
      marginal_prior_->rank() == kPoseTangentSize) {
    const double* x = marginal_prior_->keptBlocks().front().values;
    const auto it = std::find_if(window_.begin(), window_.end(),
                                 [&](const auto& entry) { return entry.second.x.data() == x; });
    if (it != window_.end()) {
      const Eigen::MatrixXd h = marginal_prior_->hessian();
      const Vector6d delta = -h.ldlt().solve(marginal_prior_->gradient());
      const Pose3 x0 = poseFromParameters(marginal_prior_->linearizationPoint().data());
      graph.priors.push_back({it->first, retract(x0, delta), Matrix6d(h.inverse())});
    }
  }
  return graph;
}

}  // namespace pidloc
