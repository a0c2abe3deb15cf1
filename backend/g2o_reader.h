#pragma once
// Reads a g2o file of the types g2o_writer.h writes (types_slam3d: VERTEX_SE3:QUAT,
// EDGE_SE3:QUAT, PARAMS_SE3OFFSET, EDGE_SE3_PRIOR, and g2o's FIX command, whose vertices become
// PoseGraph::fixed) back into a PoseGraph, undoing the writer's change of error coordinates
// (B = diag(R_m, 2 I), see g2o_writer.h). An EDGE_SE3_PRIOR with zero information on z, qx and
// qy is an x-y-yaw fix and becomes an AbsoluteEdge; any other is a PriorEdge. So a graph written
// and read back is the same problem: the same chi-square at any estimate, the same solution.
//
// Errors are std::runtime_error naming the file, the line and what was expected: a tag this
// reader does not know (the graph would silently lose it), a wrong number of values, a prior
// whose sensor offset is not the identity, a quaternion that is not a rotation.

#include <string>

#include "pidloc/backend/pose_graph.h"

namespace pidloc {

// `source` names the text in errors (its file, usually).
PoseGraph parseG2o(const std::string& text, const std::string& source);
PoseGraph readG2o(const std::string& path);

}  // namespace pidloc
