#include "pidloc/frontend/odometry/voxel_hash_map.h"

#include <cmath>

namespace pidloc::odometry {

VoxelHashMap::VoxelHashMap(double voxel_size, double max_distance, int max_points_per_voxel)
    : voxel_size_(voxel_size),
      inverse_voxel_size_(1.0 / voxel_size),
      max_distance_(max_distance),
      min_spacing2_(voxel_size * voxel_size / max_points_per_voxel),
      stride_(max_points_per_voxel) {}

void VoxelHashMap::clear() {
  keys_.clear();
  counts_.clear();
  points_.clear();
  index_.clear();
}

std::size_t VoxelHashMap::numPoints() const {
  std::size_t total = 0;
  for (int c : counts_) total += static_cast<std::size_t>(c);
  return total;
}

void VoxelHashMap::update(const std::vector<Eigen::Vector3d>& points, const Pose3& pose) {
  std::vector<Eigen::Vector3d> world(points.size());
  const Eigen::Matrix3d R = pose.linear();
  const Eigen::Vector3d t = pose.translation();
  for (std::size_t i = 0; i < points.size(); ++i) world[i] = R * points[i] + t;
  addPoints(world);
  removeFarFrom(t);
}

void VoxelHashMap::addPoints(const std::vector<Eigen::Vector3d>& world_points) {
  for (const Eigen::Vector3d& p : world_points) {
    const auto next = static_cast<std::int32_t>(keys_.size());
    const std::int32_t v = index_.findOrInsert(voxelOf(p, inverse_voxel_size_), next);
    if (v == next) {
      keys_.push_back(voxelOf(p, inverse_voxel_size_));
      counts_.push_back(0);
      points_.resize(points_.size() + stride_);
    }
    int& count = counts_[v];
    if (count == stride_) continue;
    Eigen::Vector3d* begin = &points_[static_cast<std::size_t>(v) * stride_];
    bool crowded = false;
    for (int k = 0; k < count && !crowded; ++k)
      crowded = (begin[k] - p).squaredNorm() < min_spacing2_;
    if (!crowded) begin[count++] = p;
  }
}

void VoxelHashMap::removeFarFrom(const Eigen::Vector3d& origin) {
  const double max2 = max_distance_ * max_distance_;
  std::size_t kept = 0;
  for (std::size_t v = 0; v < keys_.size(); ++v) {
    // The first point stands for the voxel, as in KISS-ICP: one distance per voxel, not 20.
    if ((points_[v * stride_] - origin).squaredNorm() > max2) continue;
    if (kept != v) {
      keys_[kept] = keys_[v];
      counts_[kept] = counts_[v];
      std::copy_n(points_.begin() + v * stride_, counts_[v], points_.begin() + kept * stride_);
    }
    ++kept;
  }
  if (kept == keys_.size()) return;
  keys_.resize(kept);
  counts_.resize(kept);
  points_.resize(kept * stride_);
  rebuildIndex();
}

void VoxelHashMap::rebuildIndex() {
  index_.clear();
  index_.reserve(keys_.size());
  for (std::size_t v = 0; v < keys_.size(); ++v) {
    index_.findOrInsert(keys_[v], static_cast<std::int32_t>(v));
  }
}

std::vector<Eigen::Vector3d> VoxelHashMap::pointCloud() const {
  std::vector<Eigen::Vector3d> cloud;
  cloud.reserve(numPoints());
  for (std::size_t v = 0; v < keys_.size(); ++v) {
    cloud.insert(cloud.end(), points_.begin() + v * stride_,
                 points_.begin() + v * stride_ + counts_[v]);
  }
  return cloud;
}

}  // namespace pidloc::odometry
