#include "pidloc/backend/sliding_window_smoother.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "pidloc/backend/solve.h"
#include "pidloc/factors/chi_square.h"
#include "pidloc/factors/innovation_gate.h"
#include "pidloc/factors/marginal_covariance.h"

namespace pidloc {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

ceres::Problem::Options problemOptions() {
  // The smoother owns every cost, loss and manifold; the Problem is rebuilt each update, which
  // for a few dozen residual blocks costs microseconds and keeps the bookkeeping trivial.
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

void requireConfig(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SmootherConfig: " + what);
}

}  // namespace

SlidingWindowSmoother::SlidingWindowSmoother(const SmootherConfig& config)
    : config_(config), manifold_(std::make_unique<PoseManifold>()) {
  requireConfig(config.window_size >= 1,
                "window_size must be >= 1, got " + std::to_string(config.window_size));
  requireConfig(config.keyframe_distance_m >= 0.0 && std::isfinite(config.keyframe_distance_m),
                "keyframe_distance_m must be finite and >= 0");
  requireConfig(config.keyframe_angle_deg >= 0.0 && std::isfinite(config.keyframe_angle_deg),
                "keyframe_angle_deg must be finite and >= 0");
  requireConfig(config.gate_confidence < 1.0, "gate_confidence must be < 1 (<= 0 disables)");
  requireConfig(config.max_iterations >= 1, "max_iterations must be >= 1");
  requireConfig(config.max_consecutive_rejections >= 0, "max_consecutive_rejections must be >= 0");
  requireConfig(config.max_consecutive_gravity_rejections >= 0,
                "max_consecutive_gravity_rejections must be >= 0");
  requireConfig(config.max_consecutive_height_rejections >= 0,
                "max_consecutive_height_rejections must be >= 0");
}

SlidingWindowSmoother::~SlidingWindowSmoother() = default;

void SlidingWindowSmoother::initialize(Key key, const Pose3& pose, const Matrix6d& covariance) {
  if (initialized()) {
    throw std::logic_error("SlidingWindowSmoother::initialize: already initialized");
  }
  auto prior = std::make_unique<PriorFactor>(pose, covariance);  // validates
  Keyframe& kf = window_[key];
  kf.key = key;
  poseToParameters(pose, kf.x.data());
  kf.prior = std::move(prior);
  last_key_ = key;
  since_keyframe_ = PoseWithCovariance{};
  newest_covariance_ = 0.5 * (covariance + covariance.transpose());
}

SlidingWindowSmoother::AbsoluteEntry SlidingWindowSmoother::makeAbsolute(
    const AbsoluteMeasurement& absolute) const {
  AbsoluteEntry entry;
  entry.covariance = absolute.covariance;
  entry.factor = std::make_unique<AbsolutePoseFactor>(
      absolute.pose,
      RobustNoise<3>(GaussianNoise3::fromCovariance(absolute.covariance), config_.absolute_loss));
  entry.loss = entry.factor->noiseModel().makeCeresLoss();
  return entry;
}

template <typename Factor>
SlidingWindowSmoother::Gated SlidingWindowSmoother::gate(const Factor& factor,
                                                         const Pose3& predicted,
                                                         const Matrix6d& predicted_covariance,
                                                         int max_streak, int* consecutive) const {
  const Innovation innovation = innovationOf(factor, predicted, predicted_covariance);
  Gated gated;
  gated.mahalanobis_squared = innovation.mahalanobis_squared;
  gated.decision = AbsoluteDecision::kAccepted;
  if (config_.gate_confidence <= 0.0) return gated;
  const ChiSquareGate chi2(innovation.dof, config_.gate_confidence);
  if (chi2.accepts(gated.mahalanobis_squared)) {
    *consecutive = 0;
  } else if (*consecutive >= max_streak) {
    *consecutive = 0;  // let one through: the streak says the estimate is off
  } else {
    ++*consecutive;
    gated.decision = AbsoluteDecision::kRejectedByGate;
  }
  return gated;
}

template <typename Factor>
AbsoluteDecision SlidingWindowSmoother::admit(std::optional<UnaryEntry<Factor>>* entry,
                                              const PoseWithCovariance& predicted, int max_streak,
                                              int* consecutive,
                                              std::optional<UnaryEntry<Factor>>* slot) const {
  if (!*entry) return AbsoluteDecision::kNone;
  const AbsoluteDecision decision =
      gate(*(*entry)->factor, predicted.pose, predicted.covariance, max_streak, consecutive)
          .decision;
  if (decision == AbsoluteDecision::kAccepted) *slot = std::move(*entry);
  return decision;
}

SmootherUpdate SlidingWindowSmoother::addFrame(Key key, const Pose3& odometry,
                                               const Matrix6d& odometry_covariance,
                                               const std::optional<AbsoluteMeasurement>& absolute,
                                               const std::optional<GravityMeasurement>& gravity,
                                               const std::optional<HeightMeasurement>& height) {
  if (!initialized()) {
    throw std::logic_error("SlidingWindowSmoother::addFrame: call initialize() first");
  }
  if (key <= last_key_) {
    throw std::invalid_argument("SlidingWindowSmoother::addFrame: key " + std::to_string(key) +
                                " must be greater than the last frame key " +
                                std::to_string(last_key_));
  }
  validatePose(odometry, "SlidingWindowSmoother::addFrame odometry");
  validateCovariance(odometry_covariance, "SlidingWindowSmoother::addFrame odometry covariance");
  std::optional<AbsoluteEntry> entry;
  if (absolute) entry = makeAbsolute(*absolute);
  std::optional<GravityEntry> gravity_entry;
  if (gravity) {
    gravity_entry = makeUnary<GravityFactor>(gravity->up, gravity->sigma_rad, config_.gravity_loss);
  }
  std::optional<HeightEntry> height_entry;
  if (height) {
    height_entry = makeUnary<HeightFactor>(height->terrain, height->body_height, height->sigma_m,
                                           config_.height_loss);
  }

  // Everything below only runs on valid input.
  const PoseWithCovariance chained = compose(since_keyframe_, {odometry, odometry_covariance});
  const Pose3 newest_pose = poseFromParameters(window_.rbegin()->second.x.data());
  const PoseWithCovariance predicted = compose({newest_pose, newest_covariance_}, chained);
  const bool keyframe =
      chained.pose.translation().norm() >= config_.keyframe_distance_m ||
      logSO3(chained.pose.linear()).norm() >= config_.keyframe_angle_deg * kDegToRad ||
      ((absolute || gravity || height) && config_.keyframe_on_absolute);
  SmootherUpdate update;
  if (!keyframe) {
    last_key_ = key;
    since_keyframe_ = chained;
    update.absolute = absolute ? AbsoluteDecision::kNotKeyframe : AbsoluteDecision::kNone;
    update.gravity = gravity ? AbsoluteDecision::kNotKeyframe : AbsoluteDecision::kNone;
    update.height = height ? AbsoluteDecision::kNotKeyframe : AbsoluteDecision::kNone;
    update.pose = predicted.pose;
    update.covariance = predicted.covariance;
    return update;
  }

  Keyframe kf;
  kf.key = key;
  poseToParameters(predicted.pose, kf.x.data());
  kf.odometry = std::make_unique<RelativePoseFactor>(chained.pose, chained.covariance);
  kf.odometry_covariance = chained.covariance;
  if (entry) {
    const Gated gated = gate(*entry->factor, predicted.pose, predicted.covariance,
                             config_.max_consecutive_rejections, &consecutive_rejections_);
    update.absolute = gated.decision;
    update.absolute_mahalanobis_squared = gated.mahalanobis_squared;
    if (gated.decision == AbsoluteDecision::kAccepted) kf.absolutes.push_back(std::move(*entry));
  }
  update.gravity = admit(&gravity_entry, predicted, config_.max_consecutive_gravity_rejections,
                         &consecutive_gravity_rejections_, &kf.gravity);
  update.height = admit(&height_entry, predicted, config_.max_consecutive_height_rejections,
                        &consecutive_height_rejections_, &kf.height);
  last_key_ = key;
  since_keyframe_ = PoseWithCovariance{};
  window_.emplace(key, std::move(kf));
  optimize();
  if (static_cast<int>(window_.size()) > config_.window_size) marginalizeOldest();
  update.keyframe = true;
  update.pose = estimate(key);
  update.covariance = newest_covariance_;
  return update;
}

SmootherUpdate SlidingWindowSmoother::addAbsolute(Key key, const AbsoluteMeasurement& absolute) {
  keyframe(key);  // throws for an unknown key
  AbsoluteEntry entry = makeAbsolute(absolute);
  const Gated gated = gate(*entry.factor, estimate(key), windowMarginal(key),
                           config_.max_consecutive_rejections, &consecutive_rejections_);
  SmootherUpdate update;
  update.keyframe = true;
  update.absolute = gated.decision;
  update.absolute_mahalanobis_squared = gated.mahalanobis_squared;
  if (gated.decision == AbsoluteDecision::kAccepted) {
    window_.at(key).absolutes.push_back(std::move(entry));
    optimize();
  }
  update.pose = estimate(key);
  update.covariance = windowMarginal(key);
  return update;
}

namespace {

// Adds the window's residual blocks to `problem`; returns the parameter blocks in key order.
template <typename Window>
std::vector<double*> buildProblem(Window& window, const PoseManifold* manifold,
                                  const MarginalizationPrior* marginal_prior,
                                  ceres::Problem* problem) {
  std::vector<double*> blocks;
  double* previous = nullptr;
  for (auto& [key, kf] : window) {
    double* x = const_cast<double*>(kf.x.data());
    problem->AddParameterBlock(x, kPoseAmbientSize, const_cast<PoseManifold*>(manifold));
    blocks.push_back(x);
    if (kf.prior) problem->AddResidualBlock(kf.prior.get(), nullptr, x);
    if (kf.odometry && previous) problem->AddResidualBlock(kf.odometry.get(), nullptr, previous, x);
    for (const auto& a : kf.absolutes) problem->AddResidualBlock(a.factor.get(), a.loss.get(), x);
    if (kf.gravity) problem->AddResidualBlock(kf.gravity->factor.get(), kf.gravity->loss.get(), x);
    if (kf.height) problem->AddResidualBlock(kf.height->factor.get(), kf.height->loss.get(), x);
    previous = x;
  }
  if (marginal_prior) {
    problem->AddResidualBlock(const_cast<MarginalizationPrior*>(marginal_prior), nullptr,
                              marginal_prior->keptValues());
  }
  return blocks;
}

}  // namespace

void SlidingWindowSmoother::optimize() {
  ceres::Problem problem(problemOptions());
  const std::vector<double*> blocks =
      buildProblem(window_, manifold_.get(), marginal_prior_.get(), &problem);
  solveQuietly(&problem, config_.linear_solver, config_.max_iterations, config_.num_threads);
  newest_covariance_ = poseMarginalCovariance(&problem, blocks, blocks.size() - 1);
}

Matrix6d SlidingWindowSmoother::windowMarginal(Key key) const {
  ceres::Problem problem(problemOptions());
  const std::vector<double*> blocks =
      buildProblem(window_, manifold_.get(), marginal_prior_.get(), &problem);
  const auto it = window_.find(key);
  return poseMarginalCovariance(&problem, blocks, std::distance(window_.begin(), it));
}

void SlidingWindowSmoother::marginalizeOldest() {
  Keyframe& oldest = window_.begin()->second;
  Keyframe& second = std::next(window_.begin())->second;
  std::vector<MarginalizationResidual> residuals;
  std::set<double*> touched = {oldest.x.data(), second.x.data()};
  if (oldest.prior) residuals.push_back({oldest.prior.get(), nullptr, {oldest.x.data()}});
  for (const auto& a : oldest.absolutes) {
    residuals.push_back({a.factor.get(), a.loss.get(), {oldest.x.data()}});
  }
  if (oldest.gravity) {
    residuals.push_back(
        {oldest.gravity->factor.get(), oldest.gravity->loss.get(), {oldest.x.data()}});
  }
  if (oldest.height) {
    residuals.push_back(
        {oldest.height->factor.get(), oldest.height->loss.get(), {oldest.x.data()}});
  }
  if (second.odometry) {
    residuals.push_back({second.odometry.get(), nullptr, {oldest.x.data(), second.x.data()}});
  }
  if (marginal_prior_) {
    residuals.push_back({marginal_prior_.get(), nullptr, marginal_prior_->keptValues()});
    for (double* x : marginal_prior_->keptValues()) touched.insert(x);
  }
  std::vector<MarginalizationBlock> blocks;
  for (auto& [key, kf] : window_) {
    if (touched.count(kf.x.data()))
      blocks.push_back({kf.x.data(), kPoseAmbientSize, manifold_.get()});
  }
  std::unique_ptr<MarginalizationPrior> prior =
      MarginalizationPrior::create(blocks, residuals, {oldest.x.data()});
  history_[oldest.key] = poseFromParameters(oldest.x.data());
  appendKeyframe(oldest, nullptr, &marginalized_);  // its incoming edge left with its predecessor
  if (second.odometry) {
    marginalized_.relatives.push_back(
        {oldest.key, second.key, second.odometry->measured(), second.odometry_covariance});
  }
  second.odometry.reset();  // now inside the prior
  marginal_prior_ = std::move(prior);
  window_.erase(window_.begin());
}

const SlidingWindowSmoother::Keyframe& SlidingWindowSmoother::keyframe(Key key) const {
  const auto it = window_.find(key);
  if (it == window_.end()) {
    throw std::out_of_range("SlidingWindowSmoother: key " + std::to_string(key) +
                            " is not a keyframe in the window");
  }
  return it->second;
}

Key SlidingWindowSmoother::lastKey() const {
  if (!initialized()) throw std::logic_error("SlidingWindowSmoother: not initialized");
  return last_key_;
}

Pose3 SlidingWindowSmoother::currentPose() const {
  if (!initialized()) throw std::logic_error("SlidingWindowSmoother: not initialized");
  return poseFromParameters(window_.rbegin()->second.x.data()) * since_keyframe_.pose;
}

Matrix6d SlidingWindowSmoother::currentCovariance() const {
  if (!initialized()) throw std::logic_error("SlidingWindowSmoother: not initialized");
  const Pose3 newest = poseFromParameters(window_.rbegin()->second.x.data());
  return compose({newest, newest_covariance_}, since_keyframe_).covariance;
}

Pose3 SlidingWindowSmoother::estimate(Key key) const {
  return poseFromParameters(keyframe(key).x.data());
}

Matrix6d SlidingWindowSmoother::marginalCovariance(Key key) const {
  keyframe(key);
  return windowMarginal(key);
}

std::vector<Key> SlidingWindowSmoother::windowKeys() const {
  std::vector<Key> keys;
  for (const auto& [key, kf] : window_) keys.push_back(key);
  return keys;
}

std::map<Key, Pose3> SlidingWindowSmoother::trajectory() const {
  std::map<Key, Pose3> out = history_;
  for (const auto& [key, kf] : window_) out[key] = poseFromParameters(kf.x.data());
  return out;
}

// A keyframe's pose, its prior and fixes, and its odometry edge from `previous` (when given).
void SlidingWindowSmoother::appendKeyframe(const Keyframe& kf, const Keyframe* previous,
                                           PoseGraph* graph) const {
  graph->poses[kf.key] = poseFromParameters(kf.x.data());
  if (kf.prior) {
    graph->priors.push_back(
        {kf.key, kf.prior->measured(), kf.prior->noiseModel().gaussian().covariance()});
  }
  if (kf.odometry && previous) {
    graph->relatives.push_back(
        {previous->key, kf.key, kf.odometry->measured(), kf.odometry_covariance});
  }
  for (const auto& a : kf.absolutes)
    graph->absolutes.push_back({kf.key, a.factor->measured(), a.covariance});
}

// The window's keyframes and the odometry edges between them (the edge into the first keyframe
// left with the keyframe before it).
void SlidingWindowSmoother::appendWindow(PoseGraph* graph) const {
  const Keyframe* previous = nullptr;
  for (const auto& entry : window_) {
    appendKeyframe(entry.second, previous, graph);
    previous = &entry.second;
  }
}

PoseGraph SlidingWindowSmoother::driveGraph() const {
  PoseGraph graph = marginalized_;
  appendWindow(&graph);
  return graph;
}

PoseGraph SlidingWindowSmoother::windowGraph() const {
  PoseGraph graph;
  appendWindow(&graph);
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
