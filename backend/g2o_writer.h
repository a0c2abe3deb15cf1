#pragma once
// g2o text export of a pose graph.
//
//   VERTEX_SE3:QUAT id x y z qx qy qz qw
//   EDGE_SE3:QUAT from to x y z qx qy qz qw  I(0,0) I(0,1) .. I(0,5) I(1,1) .. I(5,5)
//   PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1            (identity sensor offset used by the priors)
//   EDGE_SE3_PRIOR id 0 x y z qx qy qz qw  I(upper triangle, 21 values)
//   EDGE_PIDLOC_XYYAW id x y yaw  I00 I01 I02 I11 I12 I22      (pidloc's own tag, see below)
//
// g2o's EdgeSE3 / EdgeSE3Prior error is (R_m^T dt, qx, qy, qz) of T_m^-1 T_est: translation in
// the measurement frame and the quaternion's vector part, about half the rotation angle. pidloc's
// error is (dt in frame a, full-angle rotation vector), so to first order e_g2o = A e with
// A = diag(R_m^T, I/2), and the information written is A^-T Omega A^-1 -- g2o then weighs the
// same uncertainty pidloc did.
//
// EDGE_PIDLOC_XYYAW is an AbsolutePoseFactor: a map-frame fix (x, y, yaw) on a VERTEX_SE3:QUAT,
// error (x - x_m, y - y_m, wrap(yaw(R) - yaw_m)) with yaw(R) = atan2(R10, R00), followed by the
// upper triangle of its 3x3 information. g2o does not know this tag and will report it; tools
// that only want the SE(3) part can drop those lines.
//
// The file is written to a temporary beside the target and renamed, so a reader never sees a
// half-written graph.

#include <string>

#include "backend/pose_graph.h"

namespace pidloc {

std::string toG2oString(const PoseGraph& graph);
// Throws std::runtime_error naming the file when it cannot be written.
void writeG2o(const PoseGraph& graph, const std::string& path);

}  // namespace pidloc
