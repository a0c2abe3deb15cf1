#pragma once
// SO(3)/SE(3) exponential and logarithm maps, their Jacobians, and the pose perturbation that
// every pidloc factor, manifold and covariance uses:
//
//   x [+] delta = ( p + delta_p ,  R * Exp(delta_theta) ),   delta = (delta_p, delta_theta) in R^6
//
// translation perturbed in the map frame, rotation perturbed on the right (body frame). A 6x6
// pose covariance is always expressed in this (delta_p, delta_theta) tangent space.

#include <Eigen/Core>

#include "pidloc/geometry/pose.h"

namespace pidloc {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// [w]x such that [w]x v = w x v.
Eigen::Matrix3d skew(const Eigen::Vector3d& w);

Eigen::Matrix3d expSO3(const Eigen::Vector3d& theta);
Eigen::Vector3d logSO3(const Eigen::Matrix3d& rotation);

// Right Jacobian Jr(theta): Exp(theta + d) ~= Exp(theta) Exp(Jr(theta) d) for small d.
Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& theta);
// Jr^-1(theta): Log(Exp(theta) Exp(d)) ~= theta + Jr^-1(theta) d.
Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& theta);

// SE(3) exponential with tangent (rho, phi): rotation Exp(phi), translation V(phi) rho.
Pose3 expSE3(const Vector6d& xi);
Vector6d logSE3(const Pose3& pose);

// x [+] delta and its inverse: (y [-] x) such that x [+] (y [-] x) = y.
Pose3 retract(const Pose3& x, const Vector6d& delta);
Vector6d localCoordinates(const Pose3& x, const Pose3& y);

// d yawOf(R Exp(dtheta)) / d dtheta at dtheta = 0: how the heading responds to a body-frame
// rotation perturbation (1x3; equals (0, 0, 1) when roll and pitch are zero).
Eigen::RowVector3d yawJacobianRightPerturbation(const Eigen::Matrix3d& rotation);

// The covariance of a motion M seen from another frame, V M V^-1 (e.g. a LiDAR's motion as the
// vehicle's, V = T_vehicle_lidar), from the covariance of M. In this file's tangent the
// perturbed M = (t + d_t, R Exp(d_theta)) gives, to first order,
//   d_theta_v = R_V d_theta,   d_t_v = R_V d_t + R_V R [a]x d_theta,   a = R_V^T t_V
// (from R_V R Exp(d_theta) R_V^T = R_v Exp(R_V d_theta) and the translation
// t_v = R_V t + t_V - R_V R a), so Sigma_v = J Sigma J^T with J = [ R_V  R_V R [a]x ; 0  R_V ].
Matrix6d conjugatedMotionCovariance(const Pose3& V, const Pose3& motion,
                                    const Matrix6d& covariance);

}  // namespace pidloc
