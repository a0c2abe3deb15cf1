#include "pidloc/frontend/odometry/localizability.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <optional>

namespace pidloc::odometry {
namespace {
// Two rings 0.3 m apart inside a 1 m neighbourhood still make a plane (about 0.07).
constexpr double kMinSpread = 0.05;
// Fewer points are often one ring bent over a corner (a far wall meeting the road): a planar
// curve across the surfaces, whose "normal" points along the road. Dense patches are surfaces.
constexpr std::size_t kMinNeighbours = 15;

struct PlaneRow {
  Eigen::Matrix<double, 1, 6> j;
  double r = 0.0;
};

// The plane through `p`'s correspondence, as its residual row (J, r); none where there is no
// correspondence or no plane.
std::optional<PlaneRow> planeRow(const Eigen::Vector3d& p, const VoxelHashMap& map,
                                 const Pose3& pose, double radius, double max_distance2,
                                 double max_flatness, std::vector<Eigen::Vector3d>* neighbours) {
  const Eigen::Vector3d q = pose * p;
  Eigen::Vector3d closest;
  double distance2 = 0.0;
  if (!map.nearest(q, &closest, &distance2, max_distance2)) return std::nullopt;
  neighbours->clear();
  map.pointsNear(closest, radius, neighbours);
  if (neighbours->size() < kMinNeighbours) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : *neighbours) centroid += x;
  centroid /= static_cast<double>(neighbours->size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& x : *neighbours) {
    scatter += (x - centroid) * (x - centroid).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const Eigen::Vector3d& l = eigen.eigenvalues();  // ascending
  // A plane: thin across (else a corner or clutter) and spread in two directions (else a
  // line, such as one ring on a far wall, whose "normal" could point anywhere about it).
  if (l(0) > max_flatness * l(1) || l(1) < kMinSpread * l(2)) return std::nullopt;
  const Eigen::Vector3d n = eigen.eigenvectors().col(0);
  PlaneRow row;
  row.j.head<3>() = n.transpose();
  row.j.tail<3>() = -n.transpose() * pose.linear() * skew(p);
  row.r = n.dot(q - closest);
  return row;
}

}  // namespace

PlaneInformation planeInformation(const std::vector<Eigen::Vector3d>& source,
                                  const VoxelHashMap& map, const Pose3& pose, double radius,
                                  double max_correspondence_distance, double max_flatness,
                                  bool parallel) {
  const double max_distance2 = max_correspondence_distance * max_correspondence_distance;
  // The rows are found in parallel (the neighbourhoods and their eigenvectors are the cost) and
  // summed in order, so the result is the same for any number of threads.
  std::vector<std::optional<PlaneRow>> rows(source.size());
  const auto find = [&](std::size_t begin, std::size_t end) {
    std::vector<Eigen::Vector3d> neighbours;
    for (std::size_t i = begin; i < end; ++i) {
      rows[i] = planeRow(source[i], map, pose, radius, max_distance2, max_flatness, &neighbours);
    }
  };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, source.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& r) { find(r.begin(), r.end()); });
  } else {
    find(0, source.size());
  }
  PlaneInformation out;
  double sum_squared = 0.0;
  for (const std::optional<PlaneRow>& row : rows) {
    if (!row) continue;
    out.information += row->j.transpose() * row->j;
    out.gradient += row->j.transpose() * row->r;
    sum_squared += row->r * row->r;
    ++out.planes;
  }
  if (out.planes > 6) out.residual_variance = sum_squared / static_cast<double>(out.planes - 6);
  return out;
}

}  // namespace pidloc::odometry
