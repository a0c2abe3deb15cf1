#include "pidloc/backend/keyframe_smoother.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "pidloc/factors/pose_manifold.h"

namespace pidloc {
namespace {

void requireConfig(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SmootherConfig: " + what);
}

const SmootherConfig& validated(const SmootherConfig& config) {
  requireConfig(config.window.lag_s == 0.0,
                "window.lag_s must be 0: KeyframeSmoother's frames have no timestamps");
  requireConfig(config.gate_confidence < 1.0, "gate_confidence must be < 1 (<= 0 disables)");
  requireConfig(config.max_consecutive_rejections >= 0, "max_consecutive_rejections must be >= 0");
  requireConfig(config.max_consecutive_gravity_rejections >= 0,
                "max_consecutive_gravity_rejections must be >= 0");
  requireConfig(config.max_consecutive_height_rejections >= 0,
                "max_consecutive_height_rejections must be >= 0");
  return config;
}

}  // namespace

KeyframeSmoother::KeyframeSmoother(const SmootherConfig& config)
    : config_(validated(config)),
      window_(config.window),
      selector_(config.keyframe_distance_m, config.keyframe_angle_deg) {}

void KeyframeSmoother::requireInitialized(const char* call) const {
  if (!initialized()) {
    throw std::logic_error(std::string("KeyframeSmoother::") + call + ": call initialize() first");
  }
}

void KeyframeSmoother::initialize(Key key, const Pose3& pose, const Matrix6d& covariance) {
  if (initialized()) throw std::logic_error("KeyframeSmoother::initialize: already initialized");
  NewFactors factors;
  factors.addUnary(key, std::make_unique<PriorFactor>(pose, covariance),  // validates
                   GatePolicy::none(kPriorStream));
  window_.update(std::move(factors), {{key, pose}});
  last_key_ = key;
  selector_.commit({}, true);
}

UnaryMeasurement KeyframeSmoother::absolute(Key key, const AbsoluteMeasurement& m) const {
  auto factor = std::make_unique<AbsolutePoseFactor>(
      m.pose, RobustNoise<3>(GaussianNoise3::fromCovariance(m.covariance), config_.absolute_loss));
  return {key,
          std::move(factor),
          {kAbsoluteStream, config_.gate_confidence, config_.max_consecutive_rejections}};
}

UnaryMeasurement KeyframeSmoother::gravity(Key key, const GravityMeasurement& m) const {
  return {key,
          std::make_unique<GravityFactor>(m.up, m.sigma_rad, config_.gravity_loss),
          {kGravityStream, config_.gate_confidence, config_.max_consecutive_gravity_rejections}};
}

UnaryMeasurement KeyframeSmoother::height(Key key, const HeightMeasurement& m) const {
  return {key,
          std::make_unique<HeightFactor>(m.terrain, m.body_height, m.sigma_m, config_.height_loss),
          {kHeightStream, config_.gate_confidence, config_.max_consecutive_height_rejections}};
}

namespace {

// The named fields of the three kinds from the per-measurement decisions.
void summarize(SmootherUpdate* update) {
  for (const UnaryDecision& d : update->measurements) {
    if (d.stream == kAbsoluteStream) {
      update->absolute = d.decision;
      update->absolute_mahalanobis_squared = d.mahalanobis_squared;
    } else if (d.stream == kGravityStream) {
      update->gravity = d.decision;
    } else if (d.stream == kHeightStream) {
      update->height = d.decision;
    }
  }
}

}  // namespace

SmootherUpdate KeyframeSmoother::addFrame(Key key, const Pose3& odometry,
                                          const Matrix6d& odometry_covariance,
                                          std::vector<UnaryMeasurement> measurements) {
  requireInitialized("addFrame");
  if (key <= last_key_) {
    throw std::invalid_argument("KeyframeSmoother::addFrame: key " + std::to_string(key) +
                                " must be greater than the last frame key " +
                                std::to_string(last_key_));
  }
  validatePose(odometry, "KeyframeSmoother::addFrame odometry");
  validateCovariance(odometry_covariance, "KeyframeSmoother::addFrame odometry covariance");
  for (const UnaryMeasurement& m : measurements) {
    if (m.key() != key) {
      throw std::invalid_argument("KeyframeSmoother::addFrame: a " + m.gate().stream +
                                  " measurement for key " + std::to_string(m.key()) +
                                  " came with frame " + std::to_string(key));
    }
  }

  // Everything below only runs on valid input.
  const PoseWithCovariance chained = selector_.extended(odometry, odometry_covariance);
  const Key newest = window_.newestKey();
  const PoseWithCovariance predicted = fromNewestKeyframe(chained);
  const bool keyframe =
      selector_.farEnough(chained) || (!measurements.empty() && config_.keyframe_on_absolute);
  SmootherUpdate update;
  if (!keyframe) {
    for (const UnaryMeasurement& m : measurements) {
      update.measurements.push_back({key, m.gate().stream, GateDecision::kNotKeyframe, 0.0});
    }
    summarize(&update);
    selector_.commit(chained, false);
    last_key_ = key;
    update.pose = predicted.pose;
    update.covariance = predicted.covariance;
    return update;
  }

  NewFactors factors;
  factors.addRelative(newest, key, chained.pose, chained.covariance);
  factors.unaries = std::move(measurements);
  update.measurements = window_.update(std::move(factors), {{key, predicted.pose}}).unaries;
  summarize(&update);
  selector_.commit(chained, true);
  last_key_ = key;
  update.keyframe = true;
  update.pose = window_.estimate(key);
  update.covariance = window_.marginalCovariance(key);
  return update;
}

SmootherUpdate KeyframeSmoother::addFrame(Key key, const Pose3& odometry,
                                          const Matrix6d& odometry_covariance,
                                          const std::optional<AbsoluteMeasurement>& absolute,
                                          const std::optional<GravityMeasurement>& gravity,
                                          const std::optional<HeightMeasurement>& height) {
  std::vector<UnaryMeasurement> measurements;  // built first: they validate their input
  if (absolute) measurements.push_back(this->absolute(key, *absolute));
  if (gravity) measurements.push_back(this->gravity(key, *gravity));
  if (height) measurements.push_back(this->height(key, *height));
  return addFrame(key, odometry, odometry_covariance, std::move(measurements));
}

SmootherUpdate KeyframeSmoother::addMeasurements(Key key,
                                                 std::vector<UnaryMeasurement> measurements) {
  window_.estimate(key);  // throws std::out_of_range for a key not in the window
  for (const UnaryMeasurement& m : measurements) {
    if (m.key() != key) {
      throw std::invalid_argument("KeyframeSmoother::addMeasurements: a " + m.gate().stream +
                                  " measurement for key " + std::to_string(m.key()) +
                                  " came with key " + std::to_string(key));
    }
  }
  NewFactors factors;
  factors.unaries = std::move(measurements);
  SmootherUpdate update;
  update.keyframe = true;
  update.measurements = window_.update(std::move(factors)).unaries;
  summarize(&update);
  update.pose = window_.estimate(key);
  update.covariance = window_.marginalCovariance(key);
  return update;
}

SmootherUpdate KeyframeSmoother::addAbsolute(Key key, const AbsoluteMeasurement& absolute) {
  std::vector<UnaryMeasurement> measurements;
  measurements.push_back(this->absolute(key, absolute));
  return addMeasurements(key, std::move(measurements));
}

Key KeyframeSmoother::lastKey() const {
  requireInitialized("lastKey");
  return last_key_;
}

PoseWithCovariance KeyframeSmoother::fromNewestKeyframe(const PoseWithCovariance& since) const {
  const Key newest = window_.newestKey();
  return compose({window_.estimate(newest), window_.marginalCovariance(newest)}, since);
}

Pose3 KeyframeSmoother::currentPose() const {
  requireInitialized("currentPose");
  return window_.estimate(window_.newestKey()) * selector_.sinceKeyframe().pose;
}

Matrix6d KeyframeSmoother::currentCovariance() const {
  requireInitialized("currentCovariance");
  return fromNewestKeyframe(selector_.sinceKeyframe()).covariance;
}

}  // namespace pidloc
