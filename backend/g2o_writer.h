#pragma once
// g2o text export of a pose graph, in g2o's standard types only (types_slam3d), so that g2o
// (and any tool that reads its files) solves the same problem pidloc does.
//
//   VERTEX_SE3:QUAT id x y z qx qy qz qw
//   FIX id                                       (a pose of PoseGraph::fixed, held at its value)
//   EDGE_SE3:QUAT from to x y z qx qy qz qw  I(0,0) I(0,1) .. I(0,5) I(1,1) .. I(5,5)
//   PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1            (identity sensor offset used by the priors)
//   EDGE_SE3_PRIOR id 0 x y z qx qy qz qw  I(upper triangle, 21 values)
//
// g2o's EdgeSE3 / EdgeSE3Prior error is (R_m^T dt, qx, qy, qz) of T_m^-1 T_est: translation in
// the measurement frame and the quaternion's vector part, about half the rotation angle. pidloc's
// error is (dt in frame a, full-angle rotation vector), so to first order e = B e_g2o with
// B = diag(R_m, 2 I), and the information written is B^T Omega B: g2o then weighs the same
// uncertainty pidloc did.
//
// An x-y-yaw fix (AbsolutePoseFactor) is an EDGE_SE3_PRIOR too: T_m = (x_m, y_m, z of the vertex,
// Rz(yaw_m)), with zero information on z, qx and qy. Its translation error R_m^T dt is the x-y
// error rotated by -yaw_m, exactly; qz is half the yaw error to first order (for small roll and
// pitch), so the 3x3 part is B3^T Omega B3 with B3 = diag(R2(yaw_m), 2). g2o_reader.h reads such
// a prior back as the fix it was.
//
// Gravity and height edges (PoseGraph::gravities, heights) are not written: g2o has no standard
// edge for an attitude-only or a terrain-height measurement, and an unknown tag is one that g2o
// skips. A g2o solve of the file is the graph without them.
//
// The file is written to a temporary beside the target and renamed, so a reader never sees a
// half-written graph.

#include <string>

#include "pidloc/backend/pose_graph.h"

namespace pidloc {

std::string toG2oString(const PoseGraph& graph);
// Throws std::runtime_error naming the file when it cannot be written.
void writeG2o(const PoseGraph& graph, const std::string& path);

}  // namespace pidloc
