#pragma once
// What happens to a scan before registration: range cropping and voxel downsampling.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace pidloc::odometry {

// Keeps the finite points with min_range <= |p| <= max_range, in order; `timestamps`, when not
// empty, is filtered alongside. Near points are the vehicle itself and the sensor's blind zone;
// far ones are sparse and noisy. Returns how many non-finite points were dropped: the readers
// reject them, but this API also takes points from elsewhere.
std::size_t cropRange(std::vector<Eigen::Vector3d>* points, std::vector<double>* timestamps,
                      double min_range, double max_range);

// One point per voxel of `voxel_size`: the first one that falls in it (not the centroid, so
// that every kept point is a real measurement, as in KISS-ICP). Order of first occurrence.
std::vector<Eigen::Vector3d> voxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size);

}  // namespace pidloc::odometry
