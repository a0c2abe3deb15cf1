#include "pidloc/frontend/training/launch_environment.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>

#include "pidloc/io/data_error.h"

namespace pidloc {
namespace {

// The variables are not a file; the error names the environment and the variable as its place.
constexpr const char* kSource = "environment";

long long integerVariable(const std::function<const char*(const char*)>& lookup, const char* name,
                          long long lo, long long hi) {
  const char* text = lookup(name);
  const std::string expected = fmt::format("an integer in [{}, {}]", lo, hi);
  if (text == nullptr) throw DataError(kSource, name, expected + " (the variable is not set)");
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text, &end, 10);
  if (end == text || *end != '\0' || errno != 0 || value < lo || value > hi)
    throw DataError(kSource, name, expected, fmt::format("'{}'", text));
  return value;
}

}  // namespace

LaunchEnvironment parseLaunchEnvironment(const std::function<const char*(const char*)>& lookup) {
  LaunchEnvironment env;
  if (lookup("WORLD_SIZE") == nullptr) return env;
  env.world_size = int(integerVariable(lookup, "WORLD_SIZE", 1, 1 << 20));
  if (!env.distributed()) return env;
  env.rank = int(integerVariable(lookup, "RANK", 0, env.world_size - 1));
  // torchrun always sets LOCAL_RANK; a hand-written launcher with one process per machine may
  // not, and there 0 (the machine's only process, on its first GPU) is the right default.
  env.local_rank =
      lookup("LOCAL_RANK") ? int(integerVariable(lookup, "LOCAL_RANK", 0, 1 << 20)) : 0;
  const char* addr = lookup("MASTER_ADDR");
  if (addr == nullptr || *addr == '\0')
    throw DataError(kSource, "MASTER_ADDR", "the host name or address of rank 0");
  env.master_addr = addr;
  env.master_port = int(integerVariable(lookup, "MASTER_PORT", 1, 65535));
  return env;
}

LaunchEnvironment readLaunchEnvironment() {
  return parseLaunchEnvironment([](const char* name) { return std::getenv(name); });
}

}  // namespace pidloc
