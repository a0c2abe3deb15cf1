#include "pidloc/backend/pose_graph.h"

#include <stdexcept>
#include <string>

#include "pidloc/factors/gaussian_noise.h"
#include "pidloc/factors/pose_manifold.h"

namespace pidloc {
namespace {

void requireKey(const PoseGraph& graph, Key key, const std::string& edge) {
  if (graph.poses.count(key) == 0) {
    throw std::invalid_argument("pose graph: " + edge + " names pose " + std::to_string(key) +
                                ", which the graph does not have");
  }
}

}  // namespace

void validatePoseGraph(const PoseGraph& graph) {
  for (const auto& [key, pose] : graph.poses) {
    validatePose(pose, ("pose graph: pose " + std::to_string(key)).c_str());
  }
  for (size_t i = 0; i < graph.relatives.size(); ++i) {
    const RelativeEdge& e = graph.relatives[i];
    const std::string name = "relative edge " + std::to_string(i);
    requireKey(graph, e.from, name);
    requireKey(graph, e.to, name);
    validatePose(e.measured, ("pose graph: " + name + " measurement").c_str());
    validateCovariance(e.covariance, ("pose graph: " + name + " covariance").c_str());
  }
  for (size_t i = 0; i < graph.priors.size(); ++i) {
    const PriorEdge& e = graph.priors[i];
    const std::string name = "prior edge " + std::to_string(i);
    requireKey(graph, e.key, name);
    validatePose(e.measured, ("pose graph: " + name + " measurement").c_str());
    validateCovariance(e.covariance, ("pose graph: " + name + " covariance").c_str());
  }
  for (size_t i = 0; i < graph.absolutes.size(); ++i) {
    const AbsoluteEdge& e = graph.absolutes[i];
    const std::string name = "absolute edge " + std::to_string(i);
    requireKey(graph, e.key, name);
    validateFinite(e.measured.vector(), ("pose graph: " + name + " measurement").c_str());
    validateCovariance(e.covariance, ("pose graph: " + name + " covariance").c_str());
  }
}

}  // namespace pidloc
