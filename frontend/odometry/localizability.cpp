#include "pidloc/frontend/odometry/localizability.h"

#include <Eigen/Eigenvalues>

namespace pidloc::odometry {
namespace {
// Two rings 0.3 m apart inside a 1 m neighbourhood still make a plane (about 0.07).
constexpr double kMinSpread = 0.05;
// Fewer points are often one ring bent over a corner (a far wall meeting the road): a planar
// curve across the surfaces, whose "normal" points along the road. Dense patches are surfaces.
constexpr std::size_t kMinNeighbours = 15;
}  // namespace

PlaneInformation planeInformation(const std::vector<Eigen::Vector3d>& source,
                                  const VoxelHashMap& map, const Pose3& pose, double radius,
                                  double max_correspondence_distance, double max_flatness) {
  PlaneInformation out;
  double sum_squared = 0.0;
  std::vector<Eigen::Vector3d> neighbours;
  const double max_distance2 = max_correspondence_distance * max_correspondence_distance;
  for (const Eigen::Vector3d& p : source) {
    const Eigen::Vector3d q = pose * p;
    Eigen::Vector3d closest;
    double distance2 = 0.0;
    if (!map.nearest(q, &closest, &distance2, max_distance2)) continue;
    neighbours.clear();
    map.pointsNear(closest, radius, &neighbours);
    if (neighbours.size() < kMinNeighbours) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& x : neighbours) centroid += x;
    centroid /= static_cast<double>(neighbours.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& x : neighbours) {
      scatter += (x - centroid) * (x - centroid).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    const Eigen::Vector3d& l = eigen.eigenvalues();  // ascending
    // A plane: thin across (else a corner or clutter) and spread in two directions (else a
    // line, such as one ring on a far wall, whose "normal" could point anywhere about it).
    if (l(0) > max_flatness * l(1) || l(1) < kMinSpread * l(2)) continue;
    const Eigen::Vector3d n = eigen.eigenvectors().col(0);
    Eigen::Matrix<double, 1, 6> j;
    j.head<3>() = n.transpose();
    j.tail<3>() = -n.transpose() * pose.linear() * skew(p);
    out.information += j.transpose() * j;
    const double r = n.dot(q - closest);
    out.gradient += j.transpose() * r;
    sum_squared += r * r;
    ++out.planes;
  }
  if (out.planes > 6) out.residual_variance = sum_squared / static_cast<double>(out.planes - 6);
  return out;
}

}  // namespace pidloc::odometry
