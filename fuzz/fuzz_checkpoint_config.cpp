// libFuzzer target: a checkpoint's metadata. A PIDLoc checkpoint stores its configuration's YAML
// text (the archive's "config" entry) and fingerprint (frontend/pidloc/internal/checkpoint.cpp);
// storedPidlocConfig parses that text with parsePidlocConfig, and a load compares fingerprints.
// The parse is LibTorch-free (pidloc_config.cpp), so it is fuzzed here without the archive: any
// text, then the fingerprint and description a load computes. Nothing but a DataError may come
// out, and an accepted configuration must have the shapes the network indexes without checking
// (network.cpp, heads.cpp, unet.cpp: three levels, encoder widths and convolutions per stage).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/io/data_error.h"

namespace {
bool allPositive(const std::vector<int>& v, std::size_t size) {
  if (v.size() != size) return false;
  for (int x : v)
    if (x < 1) return false;
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const pidloc::PidlocConfig c =
        pidloc::parsePidlocConfig(text, "fuzz.pt (stored configuration)");
    const pidloc::PidlocNetworkConfig& n = c.network;
    const std::size_t depth = n.encoder_widths.size();
    if (depth < 3 || depth > 8 || !allPositive(n.encoder_widths, depth) ||
        !allPositive(n.encoder_convs, depth) || !allPositive(n.feature_dims, 3) ||
        !allPositive(n.point_mlp, 3) || !allPositive(n.pe_dims, 3) || !allPositive(n.psi_dims, 2) ||
        n.level_scale.size() != 3 || n.iterations < 1 || n.head_channels < 1)
      __builtin_trap();
    if (c.data.min_points > c.data.num_points || !(c.data.min_depth < c.data.max_depth))
      __builtin_trap();
    if (c.source_text != text) __builtin_trap();  // what a checkpoint stores is the text itself
    const std::string fingerprint = c.fingerprint();
    if (fingerprint.size() != 16 || fingerprint != c.fingerprint()) __builtin_trap();
    c.describeArchitecture();
  } catch (const pidloc::DataError&) {
  }
  return 0;
}
