#pragma once
// Composing uncertain poses in pidloc's tangent (geometry/lie.h): x [+] d = (p + d_p, R Exp(d_th)).
//
// c = a * b:  p_c = p_a + R_a t_b,  R_c = R_a R_b. To first order
//   d_c = D_a d_a + D_b d_b,
//   D_a = [ I  -R_a [t_b]x ; 0  R_b^T ],   D_b = [ R_a  0 ; 0  I ],
// where d_b is b's own tangent (b a relative motion: t_b + d_p, R_b Exp(d_th)), and
//   Sigma_c = D_a Sigma_a D_a^T + D_b Sigma_b D_b^T   for independent a and b.
// Used to chain odometry between keyframes and to predict a pose's covariance for gating.

#include "pidloc/geometry/lie.h"

namespace pidloc {

struct PoseWithCovariance {
  Pose3 pose = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Zero();
};

void composeJacobians(const Pose3& a, const Pose3& b, Matrix6d* d_a, Matrix6d* d_b);
PoseWithCovariance compose(const PoseWithCovariance& a, const PoseWithCovariance& b);

}  // namespace pidloc
