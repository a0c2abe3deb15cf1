// libFuzzer target: trajectory (KITTI, TUM), times.txt, OXTS, timestamp and split-file parsers.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pidloc/io/cross_view.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/timestamps.h"
#include "pidloc/io/trajectory.h"

namespace {
template <typename F>
void expectOnlyDataErrors(F&& parse) {
  try {
    parse();
  } catch (const pidloc::DataError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  expectOnlyDataErrors([&] { pidloc::parseKittiTrajectory(text, "fuzz"); });
  expectOnlyDataErrors([&] { pidloc::parseTumTrajectory(text, "fuzz"); });
  expectOnlyDataErrors([&] { pidloc::detectTrajectoryFormat(text, "fuzz"); });
  expectOnlyDataErrors([&] { pidloc::parseTimes(text, "fuzz"); });
  expectOnlyDataErrors([&] { pidloc::parseOxtsPacket(text, "fuzz"); });
  expectOnlyDataErrors([&] { pidloc::parseTimestamps(text, "fuzz"); });
  expectOnlyDataErrors([&] { pidloc::parseSplitFile(text, "fuzz"); });
  return 0;
}
