#pragma once
// A pose graph as plain data: initial/current poses and the measurements between them. The
// batch optimizer solves one, the sliding-window smoother exports its window as one, and
// g2o_writer.h writes any of them (gravity and height edges excepted: g2o has no standard type
// for them).

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "pidloc/factors/height_factor.h"
#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

// A state's identity, e.g. its frame index.
using Key = std::int64_t;

// T_from^-1 T_to measured, covariance as RelativePoseFactor defines it.
struct RelativeEdge {
  Key from = 0;
  Key to = 0;
  Pose3 measured = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Identity();
};

// A full 6-DoF prior, covariance as PriorFactor defines it.
struct PriorEdge {
  Key key = 0;
  Pose3 measured = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Identity();
};

// A map-frame (x, y, yaw) fix with its 3x3 covariance (AbsolutePoseFactor).
struct AbsoluteEdge {
  Key key = 0;
  Pose2 measured;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// The map's up axis measured in the body frame (GravityFactor), with the 2x2 covariance of the
// tilt error in the factor's basis (isotropic: sigma^2 I).
struct GravityEdge {
  Key key = 0;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
};

// The body `body_height` above a terrain plane (HeightFactor), 1-sigma `sigma_m`.
struct HeightEdge {
  Key key = 0;
  TerrainPlane terrain;
  double body_height = 0.0;
  double sigma_m = 1.0;
};

struct PoseGraph {
  std::map<Key, Pose3> poses;
  // Poses held at their values in `poses` (g2o's FIX, Ceres' SetParameterBlockConstant): the
  // gauge of a graph that has no prior, e.g. its first pose.
  std::set<Key> fixed;
  std::vector<RelativeEdge> relatives;
  std::vector<PriorEdge> priors;
  std::vector<AbsoluteEdge> absolutes;
  std::vector<GravityEdge> gravities;
  std::vector<HeightEdge> heights;
};

// Throws std::invalid_argument on an edge or a fixed key naming a pose the graph lacks, a
// non-finite value or a covariance that is not symmetric positive definite; the message names
// the edge.
void validatePoseGraph(const PoseGraph& graph);

}  // namespace pidloc
