#pragma once
// KITTI raw timestamps.txt: "2011-09-26 13:02:25.964389445" a line (UTC, nanoseconds).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc {

// A time as whole seconds since the Unix epoch plus nanoseconds, so no precision is lost;
// seconds() gives a double for arithmetic.
struct Timestamp {
  std::int64_t unix_seconds = 0;
  std::int32_t nanoseconds = 0;
  double seconds() const { return double(unix_seconds) + 1e-9 * nanoseconds; }
  static Timestamp fromSeconds(double seconds);
};

Timestamp parseTimestamp(std::string_view text, const std::string& source,
                         const std::string& place);
std::string formatTimestamp(const Timestamp& t);  // KITTI's format, nanoseconds

std::vector<Timestamp> parseTimestamps(std::string_view text, const std::string& source);
std::vector<Timestamp> readTimestamps(const std::filesystem::path& path);
void writeTimestamps(const std::filesystem::path& path, const std::vector<Timestamp>& stamps);

}  // namespace pidloc
