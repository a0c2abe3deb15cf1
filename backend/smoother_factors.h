#pragma once
// What goes into SlidingWindowSmoother::update(): GTSAM's "new factors" of a fixed-lag smoother,
// for a window of 6-DoF poses.
//
// A UnaryMeasurement is any factor on one pose (unary_pose_factor.h: a fix, a gravity or a
// height reading, a prior, or a type of the user's own) together with its gate policy: the
// window tests it against its prediction before it enters (innovation_gate.h), counting
// rejections per stream. The measurement owns its factor and the Ceres loss of the factor's
// noise model, so a robust factor is robust in the window with no extra step.
//
// A new measurement type is one new factor class: the window adds, gates, marginalizes and
// exports it through this wrapper. Exporting to a PoseGraph (windowGraph(), driveGraph()) needs
// an edge type; appendEdge() below knows pidloc's four, and a factor of another type is left out
// of the exported graph (not of the window).

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pidloc/backend/pose_graph.h"
#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/gravity_factor.h"
#include "pidloc/factors/height_factor.h"
#include "pidloc/factors/innovation_gate.h"
#include "pidloc/factors/prior_factor.h"

namespace pidloc {

// How a unary measurement is tested before it enters the window. The chi-square test
// d^2 = e^T (H P H^T + R)^-1 e against the quantile at `confidence` (innovation_gate.h), with P
// the pose's predicted covariance. Rejections are counted per `stream`: after
// `max_consecutive_rejections` in a row the next one of that stream is let through, since a long
// streak says that the estimate, not the measurements, has gone wrong.
struct GatePolicy {
  std::string stream = "unary";
  double confidence = 0.0;  // in (0, 1); <= 0: never gated
  int max_consecutive_rejections = 0;

  bool gated() const { return confidence > 0.0; }
  static GatePolicy none(std::string stream = "unary") { return {std::move(stream), 0.0, 0}; }
};

// A factor's edge in a PoseGraph, for the types that have one.
void appendEdge(Key key, const PriorFactor& factor, PoseGraph* graph);
void appendEdge(Key key, const AbsolutePoseFactor& factor, PoseGraph* graph);
void appendEdge(Key key, const GravityFactor& factor, PoseGraph* graph);
void appendEdge(Key key, const HeightFactor& factor, PoseGraph* graph);
template <typename Factor>
void appendEdge(Key, const Factor&, PoseGraph*) {}  // no edge type: left out of the export

// The decision on a gated measurement.
enum class GateDecision { kNone, kAccepted, kRejectedByGate, kNotKeyframe };

class UnaryMeasurement {
 public:
  // `Factor`: a UnaryPoseFactor (error(x, &H) and noiseModel()). Throws std::invalid_argument
  // for a null factor, or for a gate confidence >= 1 or a negative streak.
  template <typename Factor>
  UnaryMeasurement(Key key, std::unique_ptr<Factor> factor, GatePolicy gate)
      : key_(key), gate_(std::move(gate)) {
    if (!factor) throw std::invalid_argument("UnaryMeasurement: null factor");
    validateGate();
    loss_ = factor->noiseModel().makeCeresLoss();  // null: Gaussian
    model_ = std::make_unique<Model<Factor>>(std::move(factor));
  }

  Key key() const { return key_; }
  const GatePolicy& gate() const { return gate_; }
  ceres::CostFunction* cost() const { return model_->cost(); }
  ceres::LossFunction* loss() const { return loss_.get(); }
  // The innovation against a predicted pose with covariance P (lie.h tangent).
  Innovation innovation(const Pose3& predicted, const Matrix6d& covariance) const {
    return model_->innovation(predicted, covariance);
  }
  void appendTo(PoseGraph* graph) const { model_->appendTo(key_, graph); }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual ceres::CostFunction* cost() = 0;
    virtual Innovation innovation(const Pose3& x, const Matrix6d& p) const = 0;
    virtual void appendTo(Key key, PoseGraph* graph) const = 0;
  };
  template <typename Factor>
  struct Model final : Concept {
    explicit Model(std::unique_ptr<Factor> f) : factor(std::move(f)) {}
    ceres::CostFunction* cost() override { return factor.get(); }
    Innovation innovation(const Pose3& x, const Matrix6d& p) const override {
      return innovationOf(*factor, x, p);
    }
    void appendTo(Key key, PoseGraph* graph) const override { appendEdge(key, *factor, graph); }
    std::unique_ptr<Factor> factor;
  };
  void validateGate() const;

  Key key_;
  GatePolicy gate_;
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<Concept> model_;
};

// One update's new factors: odometry (or any relative pose measurement, Gaussian, covariance
// as RelativePoseFactor defines it) between poses in the window or new in this update, and unary
// measurements on them.
struct NewFactors {
  std::vector<RelativeEdge> relatives;
  std::vector<UnaryMeasurement> unaries;

  void addRelative(Key from, Key to, const Pose3& measured, const Matrix6d& covariance) {
    relatives.push_back({from, to, measured, covariance});
  }
  template <typename Factor>
  void addUnary(Key key, std::unique_ptr<Factor> factor, GatePolicy gate = GatePolicy::none()) {
    unaries.emplace_back(key, std::move(factor), std::move(gate));
  }
};

}  // namespace pidloc
