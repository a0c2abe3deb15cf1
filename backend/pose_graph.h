#pragma once
// A pose graph as plain data: initial/current poses and the measurements between them. The
// batch optimizer solves one, the sliding-window smoother exports its window as one, and
// g2o_writer.h writes any of them.

#include <cstdint>
#include <map>
#include <vector>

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

struct PoseGraph {
  std::map<Key, Pose3> poses;
  std::vector<RelativeEdge> relatives;
  std::vector<PriorEdge> priors;
  std::vector<AbsoluteEdge> absolutes;
};

// Throws std::invalid_argument on an edge naming a pose the graph lacks, a non-finite value or
// a covariance that is not symmetric positive definite; the message names the edge.
void validatePoseGraph(const PoseGraph& graph);

}  // namespace pidloc
