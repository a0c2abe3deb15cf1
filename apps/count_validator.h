#pragma once
// The validator of every count option (frames, threads, starts, seeds). An unsigned option takes
// "-3" as 2^64 - 3, and CLI11's own range check prints its limit as a 300-digit double; this one
// accepts whole numbers in [min, max] only and says so.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <limits>
#include <string>

namespace pidloc::apps {

inline CLI::Validator wholeNumber(std::uint64_t min = 0,
                                  std::uint64_t max = std::numeric_limits<std::uint64_t>::max()) {
  const std::string range = max == std::numeric_limits<std::uint64_t>::max()
                                ? std::to_string(min) + " or more"
                                : std::to_string(min) + " to " + std::to_string(max);
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        const std::string expected = "a whole number, " + range + " (got '" + text + "')";
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
          return expected;
        try {
          const unsigned long long value = std::stoull(text);
          if (value < min || value > max) return expected;
        } catch (const std::exception&) {
          return expected;
        }
        return {};
      },
      "WHOLE NUMBER " + range);
}

}  // namespace pidloc::apps
