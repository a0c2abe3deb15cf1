// libFuzzer target: the Velodyne .bin parser on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "pidloc/io/data_error.h"
#include "pidloc/io/point_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const pidloc::PointCloud cloud =
        pidloc::parseVelodyneScan(reinterpret_cast<const char*>(data), size, "fuzz");
    if (cloud.size() != size / 16) __builtin_trap();  // every 16 bytes must become one point
  } catch (const pidloc::DataError&) {
  }
  return 0;
}
