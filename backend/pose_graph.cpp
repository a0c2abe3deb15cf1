#include "pidloc/backend/pose_graph.h"

#include <cmath>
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
  for (const Key key : graph.fixed) requireKey(graph, key, "the fixed set");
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
  for (size_t i = 0; i < graph.gravities.size(); ++i) {
    const GravityEdge& e = graph.gravities[i];
    const std::string name = "gravity edge " + std::to_string(i);
    requireKey(graph, e.key, name);
    validateFinite(e.up, ("pose graph: " + name + " up axis").c_str());
    if (e.up.norm() == 0.0) {
      throw std::invalid_argument("pose graph: " + name + " has a zero up axis");
    }
    validateCovariance(e.covariance, ("pose graph: " + name + " covariance").c_str());
  }
  for (size_t i = 0; i < graph.heights.size(); ++i) {
    const HeightEdge& e = graph.heights[i];
    const std::string name = "height edge " + std::to_string(i);
    requireKey(graph, e.key, name);
    const Eigen::Vector4d plane(e.terrain.height, e.terrain.gradient.x(), e.terrain.gradient.y(),
                                e.body_height);
    validateFinite(plane, ("pose graph: " + name + " plane and height").c_str());
    validateFinite(e.terrain.centre, ("pose graph: " + name + " plane centre").c_str());
    if (!(std::isfinite(e.sigma_m) && e.sigma_m > 0.0)) {
      throw std::invalid_argument("pose graph: " + name + " sigma_m must be finite and > 0, got " +
                                  std::to_string(e.sigma_m));
    }
  }
}

}  // namespace pidloc
