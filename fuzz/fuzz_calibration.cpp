// libFuzzer target: every KITTI calibration parser on arbitrary text. A DataError is the
// expected answer to bad input; anything else (crash, other exception, sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pidloc/io/data_error.h"
#include "pidloc/io/kitti_calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    pidloc::parseCamToCamCalibration(text, "fuzz");
  } catch (const pidloc::DataError&) {
  }
  try {
    pidloc::parseRigidCalibration(text, "fuzz");
  } catch (const pidloc::DataError&) {
  }
  try {
    pidloc::parseOdometryCalibration(text, "fuzz");
  } catch (const pidloc::DataError&) {
  }
  return 0;
}
