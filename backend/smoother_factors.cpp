#include "pidloc/backend/smoother_factors.h"

#include <cmath>
#include <string>

namespace pidloc {

void appendEdge(Key key, const PriorFactor& factor, PoseGraph* graph) {
  graph->priors.push_back({key, factor.measured(), factor.noiseModel().gaussian().covariance()});
}

void appendEdge(Key key, const AbsolutePoseFactor& factor, PoseGraph* graph) {
  graph->absolutes.push_back({key, factor.measured(), factor.noiseModel().gaussian().covariance()});
}

void appendEdge(Key key, const GravityFactor& factor, PoseGraph* graph) {
  graph->gravities.push_back(
      {key, factor.measuredUp(), factor.noiseModel().gaussian().covariance()});
}

void appendEdge(Key key, const HeightFactor& factor, PoseGraph* graph) {
  graph->heights.push_back({key, factor.terrain(), factor.bodyHeight(),
                            std::sqrt(factor.noiseModel().gaussian().covariance()(0, 0))});
}

void UnaryMeasurement::validateGate() const {
  if (!(gate_.confidence < 1.0)) {
    throw std::invalid_argument("UnaryMeasurement: gate confidence of stream '" + gate_.stream +
                                "' must be < 1 (<= 0: no gate), got " +
                                std::to_string(gate_.confidence));
  }
  if (gate_.max_consecutive_rejections < 0) {
    throw std::invalid_argument("UnaryMeasurement: max_consecutive_rejections of stream '" +
                                gate_.stream + "' must be >= 0");
  }
}

}  // namespace pidloc
