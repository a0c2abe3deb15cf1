#pragma once
// Localizability: how firmly the scan's surfaces pin each direction of the pose, from the
// point-to-plane information at the registered pose (Zhang et al.'s degeneracy factor for
// LOAM; X-ICP, Tuna et al. 2023).
//
// Why not ICP's own (point-to-point) information: on a straight road between smooth walls a
// spinning LiDAR's rings on the ground and the walls move with the sensor, so point-to-point
// residuals "see" the along-track motion that the surfaces do not constrain at all. ICP then
// settles near its prediction, confident and wrong: on the simulated KITTI 00 start it tracked
// 0.15-0.6 of the true motion for 15 frames with a point-to-point covariance of 2 cm. Planes
// carry information only along their normals, so the ground and the walls say nothing along
// the road, and the pose's covariance there is as large as it should be.
//
// For each source point p (scan frame) with its map correspondence at the registered pose
// T = (t, R): the normal n of the map points within `radius` of the correspondence (the
// smallest eigenvector of their scatter, kept when they are planar: smallest eigenvalue below
// `max_flatness` times the middle one, and the middle one not below 0.05 times the largest, so
// that one ring on a far wall, a line, gives no normal; and at least 15 points, as one ring bent
// over the corner of a far wall and the road is a planar curve too). Its residual and Jacobian
// in the tangent
// x [+] d = (t + d_p, R Exp(d_theta)) of geometry/lie.h:
//   r = n^T (T p - m),   J = [ n^T,  -n^T R [p]x ],
// where m is the correspondence (the nearest map point). information = sum J^T J, gradient = sum
// J^T r, residual_variance = sum r^2 / (planes - 6).

#include <Eigen/Core>
#include <vector>

#include "pidloc/frontend/odometry/voxel_hash_map.h"
#include "pidloc/geometry/lie.h"

namespace pidloc::odometry {

struct PlaneInformation {
  Matrix6d information = Matrix6d::Zero();  // pose tangent (d_p, d_theta) of `pose`
  Vector6d gradient = Vector6d::Zero();     // sum J^T r, same tangent
  double residual_variance = 0.0;           // m^2, along the normals
  std::size_t planes = 0;                   // correspondences on a planar neighbourhood
};

// `parallel`: find the planes on TBB's threads; the sums, and so the result, are the same.
PlaneInformation planeInformation(const std::vector<Eigen::Vector3d>& source,
                                  const VoxelHashMap& map, const Pose3& pose, double radius,
                                  double max_correspondence_distance, double max_flatness = 0.1,
                                  bool parallel = false);

}  // namespace pidloc::odometry
