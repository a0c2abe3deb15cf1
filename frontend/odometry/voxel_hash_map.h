#pragma once
// The local map of KISS-ICP: world-frame points binned in voxels of `voxel_size`, at most
// `max_points_per_voxel` per voxel and no two closer than voxel_size / sqrt(max_points_per_voxel)
// (so a voxel's budget is spread over its volume rather than spent on the first sweep that hit
// it). Voxels farther than `max_distance` from the vehicle are dropped after each update, which
// bounds memory and keeps the map local (old, drifted parts never pull on the current scan).

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "pidloc/frontend/odometry/voxel_grid.h"
#include "pidloc/geometry/pose.h"

namespace pidloc::odometry {

class VoxelHashMap {
 public:
  VoxelHashMap(double voxel_size, double max_distance, int max_points_per_voxel);

  void clear();
  bool empty() const { return keys_.empty(); }
  std::size_t numVoxels() const { return keys_.size(); }
  std::size_t numPoints() const;
  double voxelSize() const { return voxel_size_; }

  // Adds `points` (sensor frame) seen from `pose`, then drops the voxels far from it.
  void update(const std::vector<Eigen::Vector3d>& points, const Pose3& pose);
  void addPoints(const std::vector<Eigen::Vector3d>& world_points);
  void removeFarFrom(const Eigen::Vector3d& origin);

  // The map point closest to `query` among the 27 voxels around it, if one is closer than
  // sqrt(max_distance2). False otherwise. Exact within one voxel of `query`, which is all ICP
  // needs: its correspondence gate (3 sigma) is below the voxel size in steady state.
  bool nearest(const Eigen::Vector3d& query, Eigen::Vector3d* closest, double* distance2,
               double max_distance2 = std::numeric_limits<double>::infinity()) const {
    const Eigen::Vector3d scaled = query * inverse_voxel_size_;
    const Voxel centre(static_cast<int>(std::floor(scaled.x())),
                       static_cast<int>(std::floor(scaled.y())),
                       static_cast<int>(std::floor(scaled.z())));
    // Squared gap from the query to the faces of its voxel, below (-1) and above (+1) on each
    // axis: a neighbour whose box is farther than the best point so far cannot hold a closer
    // one. Searching the centre voxel first usually finds a point within a fraction of a voxel,
    // which then skips most of the 26 hash look-ups and their points.
    double gap2[3][2];
    for (int a = 0; a < 3; ++a) {
      const double below = (scaled[a] - centre[a]) * voxel_size_;
      gap2[a][0] = below * below;
      gap2[a][1] = (voxel_size_ - below) * (voxel_size_ - below);
    }
    double best = max_distance2;
    const Eigen::Vector3d* best_point = nullptr;
    auto search = [&](int dx, int dy, int dz) {
      const double box2 = (dx ? gap2[0][dx > 0] : 0.0) + (dy ? gap2[1][dy > 0] : 0.0) +
                          (dz ? gap2[2][dz > 0] : 0.0);
      if (box2 >= best) return;
      const std::int32_t v = index_.find(centre + Voxel(dx, dy, dz));
      if (v == VoxelIndex::kAbsent) return;
      const Eigen::Vector3d* begin = &points_[static_cast<std::size_t>(v) * stride_];
      for (int k = 0; k < counts_[v]; ++k) {
        const double d2 = (begin[k] - query).squaredNorm();
        if (d2 < best) {
          best = d2;
          best_point = begin + k;
        }
      }
    };
    search(0, 0, 0);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx || dy || dz) search(dx, dy, dz);
        }
      }
    }
    if (best_point == nullptr) return false;
    *closest = *best_point;
    *distance2 = best;
    return true;
  }

  std::vector<Eigen::Vector3d> pointCloud() const;

  // Every map point within `radius` of `query`, appended to `out`: the neighbourhood of a
  // surface normal. Voxels whose box lies farther than `radius` are not looked up.
  void pointsNear(const Eigen::Vector3d& query, double radius,
                  std::vector<Eigen::Vector3d>* out) const {
    const Eigen::Vector3d scaled = query * inverse_voxel_size_;
    const Voxel centre(static_cast<int>(std::floor(scaled.x())),
                       static_cast<int>(std::floor(scaled.y())),
                       static_cast<int>(std::floor(scaled.z())));
    const int span = static_cast<int>(std::ceil(radius * inverse_voxel_size_));
    const double r2 = radius * radius;
    // Gap from the query to the box of the voxel `k` steps away on axis `a`.
    const auto gap = [&](int a, int k) {
      if (k == 0) return 0.0;
      const double below = (scaled[a] - centre[a]) * voxel_size_;
      return k < 0 ? below + (-k - 1) * voxel_size_ : (voxel_size_ - below) + (k - 1) * voxel_size_;
    };
    for (int dx = -span; dx <= span; ++dx) {
      const double gx = gap(0, dx) * gap(0, dx);
      if (gx > r2) continue;
      for (int dy = -span; dy <= span; ++dy) {
        const double gxy = gx + gap(1, dy) * gap(1, dy);
        if (gxy > r2) continue;
        for (int dz = -span; dz <= span; ++dz) {
          if (gxy + gap(2, dz) * gap(2, dz) > r2) continue;
          const std::int32_t v = index_.find(centre + Voxel(dx, dy, dz));
          if (v == VoxelIndex::kAbsent) continue;
          const Eigen::Vector3d* begin = &points_[static_cast<std::size_t>(v) * stride_];
          for (int k = 0; k < counts_[v]; ++k) {
            if ((begin[k] - query).squaredNorm() <= r2) out->push_back(begin[k]);
          }
        }
      }
    }
  }

 private:
  void rebuildIndex();

  double voxel_size_, inverse_voxel_size_, max_distance_, min_spacing2_;
  int stride_;  // max points per voxel: voxel v owns points_[v * stride_, v * stride_ + counts_[v])
  std::vector<Voxel> keys_;
  std::vector<int> counts_;
  std::vector<Eigen::Vector3d> points_;
  VoxelIndex index_;
};

}  // namespace pidloc::odometry
