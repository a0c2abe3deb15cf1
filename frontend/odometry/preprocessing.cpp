#include "pidloc/frontend/odometry/preprocessing.h"

#include "pidloc/frontend/odometry/voxel_grid.h"

namespace pidloc::odometry {

std::size_t cropRange(std::vector<Eigen::Vector3d>* points, std::vector<double>* timestamps,
                      double min_range, double max_range) {
  const bool timed = timestamps != nullptr && timestamps->size() == points->size();
  const double min2 = min_range * min_range, max2 = max_range * max_range;
  std::size_t kept = 0, non_finite = 0;
  for (std::size_t i = 0; i < points->size(); ++i) {
    const Eigen::Vector3d& p = (*points)[i];
    if (!p.allFinite()) {
      ++non_finite;
      continue;
    }
    const double range2 = p.squaredNorm();
    if (range2 < min2 || range2 > max2) continue;
    (*points)[kept] = p;
    if (timed) (*timestamps)[kept] = (*timestamps)[i];
    ++kept;
  }
  points->resize(kept);
  if (timed) timestamps->resize(kept);
  return non_finite;
}

std::vector<Eigen::Vector3d> voxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size) {
  const double inverse = 1.0 / voxel_size;
  VoxelIndex occupied;
  occupied.reserve(points.size() / 2);
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points.size() / 2);
  for (const Eigen::Vector3d& p : points) {
    const auto next = static_cast<std::int32_t>(kept.size());
    if (occupied.findOrInsert(voxelOf(p, inverse), next) == next) kept.push_back(p);
  }
  return kept;
}

}  // namespace pidloc::odometry
