// libFuzzer target: the one validating YAML reader (io/config_reader.h). Any text is parsed and
// every kind of value is asked for under the keys the shipped configurations use most; nothing
// but a DataError may come out, and a key given twice must be one.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pidloc/io/config_reader.h"
#include "pidloc/io/data_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    pidloc::ConfigFile file = pidloc::ConfigFile::parse(text, "fuzz.yaml");
    pidloc::ConfigSection root = file.root();
    for (const char* name : {"localization", "smoother", "odometry", "relocalization", "train"}) {
      pidloc::ConfigSection s = root.section(name);
      s.number("interval_m", 1.0, 0.0, 1e6);
      s.integer("window_size", 1, 1, 1000);
      s.flag("enabled", true);
      s.text("model", "");
      s.numbers("gains", {1.0, 2.0}, 2, -10.0, 10.0);
      s.section("grid").number("confidence", 0.5, 0.0, 1.0);
    }
    file.finish();
  } catch (const pidloc::DataError&) {
  }
  return 0;
}
