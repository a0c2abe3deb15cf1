#pragma once
// Planar and spatial poses in the conventions of shared/DESIGN.md: map frame East-North-Up,
// vehicle x forward / y left / z up, yaw counter-clockwise from East, radians.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pidloc {

using Pose3 = Eigen::Isometry3d;

// A 3-DoF pose (x, y, yaw): the quantity PIDLoc estimates and AbsolutePoseFactor measures.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Vector3d vector() const { return {x, y, yaw}; }
  static Pose2 fromVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
};

// Wraps an angle to (-pi, pi].
double wrapAngle(double angle);

// Heading of the body x axis projected onto the map's x-y plane: atan2(R10, R00). For a
// rotation R = Rz(yaw) Ry(pitch) Rx(roll) this is exactly `yaw`, whatever roll and pitch are.
double yawOf(const Eigen::Matrix3d& rotation);

// R = Rz(yaw) * Ry(pitch) * Rx(roll): the aerospace (z-y'-x'') order that KITTI's OXTS uses.
Eigen::Matrix3d rotationFromRollPitchYaw(double roll, double pitch, double yaw);
// Inverse of rotationFromRollPitchYaw: (roll, pitch, yaw), pitch in [-pi/2, pi/2].
Eigen::Vector3d rollPitchYawOf(const Eigen::Matrix3d& rotation);

// The map's up axis e_z in the body frame of a body-to-map rotation: R^T e_z, what an
// accelerometer at rest reads (normalized). Its angle to another such vector is the tilt
// (roll and pitch together) between the two attitudes.
Eigen::Vector3d upInBody(const Eigen::Matrix3d& rotation);
// The angle between two directions (any length, not zero), in [0, pi]: atan2(|a x b|, a . b),
// which keeps its digits near 0 where acos of the dot product loses half of them.
double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// SE(3) -> SE(2): keeps x, y and yawOf(R); drops z, roll and pitch.
Pose2 toPose2(const Pose3& pose);
// SE(2) -> SE(3) with zero roll and pitch at height z.
Pose3 toPose3(const Pose2& pose, double z = 0.0);

// a * b, a^-1 and a^-1 * b on SE(2); yaw wrapped.
Pose2 compose(const Pose2& a, const Pose2& b);
Pose2 inverse(const Pose2& a);
Pose2 between(const Pose2& a, const Pose2& b);
Eigen::Vector2d transformPoint(const Pose2& pose, const Eigen::Vector2d& point);

// Jacobians of c = compose(a, b) with respect to the vector forms (x, y, yaw) of a and b.
void composeJacobians(const Pose2& a, const Pose2& b, Eigen::Matrix3d* d_a, Eigen::Matrix3d* d_b);

// KITTI's cameras (x right, y down, z forward) -> the vehicle convention (x forward, y left,
// z up): v = R c. A camera-frame trajectory T becomes R T R^T in the vehicle convention.
inline Eigen::Matrix3d vehicleFromCameraAxes() {
  return (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
}

// Makes a matrix read from a file into an exact rotation (nearest in Frobenius norm, det +1).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& m);
// True when |R^T R - I| and |det R - 1| are below `tolerance`.
bool isRotation(const Eigen::Matrix3d& m, double tolerance = 1e-3);

}  // namespace pidloc
