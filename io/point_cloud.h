#pragma once
// KITTI Velodyne scans (.bin): float32 x, y, z, reflectance per point, little-endian, no header.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace pidloc {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;  // metres, sensor frame (x forward, y left, z up)
  std::vector<float> reflectance;       // [0, 1]

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

// Parses a .bin image in memory. A size that is not a multiple of 16 bytes, or a NaN or
// infinite coordinate, is a DataError naming `source` and the byte offset.
PointCloud parseVelodyneScan(const char* data, std::size_t size, const std::string& source);
PointCloud readVelodyneScan(const std::filesystem::path& path);
void writeVelodyneScan(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace pidloc
