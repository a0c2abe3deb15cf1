#include "pidloc/io/point_cloud.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {
namespace {
constexpr std::size_t kPointBytes = 4 * sizeof(float);
static_assert(sizeof(float) == 4, "KITTI scans are float32");
}  // namespace

PointCloud parseVelodyneScan(const char* data, std::size_t size, const std::string& source) {
  if (size % kPointBytes != 0) {
    throw DataError(source, fmt::format("byte {}", size - size % kPointBytes),
                    "a size that is a multiple of 16 bytes (float32 x, y, z, reflectance)",
                    fmt::format("{} bytes", size));
  }
  PointCloud cloud;
  const std::size_t count = size / kPointBytes;
  cloud.points.reserve(count);
  cloud.reflectance.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    float v[4];
    std::memcpy(v, data + i * kPointBytes, kPointBytes);
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(v[k])) {
        throw DataError(source,
                        fmt::format("byte {} (point {}, value {})", i * kPointBytes + 4 * k, i, k),
                        "finite float32 values", fmt::format("{}", v[k]));
      }
    }
    cloud.points.emplace_back(v[0], v[1], v[2]);
    cloud.reflectance.push_back(v[3]);
  }
  return cloud;
}

PointCloud readVelodyneScan(const std::filesystem::path& path) {
  const std::vector<char> bytes = readBinaryFile(path);
  return parseVelodyneScan(bytes.data(), bytes.size(), path.string());
}

void writeVelodyneScan(const std::filesystem::path& path, const PointCloud& cloud) {
  if (cloud.reflectance.size() != cloud.points.size()) {
    throw DataError(path.string(), "", "one reflectance per point",
                    fmt::format("{} for {} points", cloud.reflectance.size(), cloud.points.size()));
  }
  std::vector<float> buffer;
  buffer.reserve(cloud.size() * 4);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    buffer.insert(buffer.end(), {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(),
                                 cloud.reflectance[i]});
  }
  writeFileAtomically(path, std::string_view(reinterpret_cast<const char*>(buffer.data()),
                                             buffer.size() * sizeof(float)));
}

}  // namespace pidloc
