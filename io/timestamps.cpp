#include "pidloc/io/timestamps.h"

#include <fmt/format.h>

#include <cmath>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {
namespace {
// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
std::int64_t daysFromCivil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

void civilFromDays(std::int64_t z, std::int64_t* y, unsigned* m, unsigned* d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  *d = doy - (153 * mp + 2) / 5 + 1;
  *m = mp < 10 ? mp + 3 : mp - 9;
  *y = static_cast<std::int64_t>(yoe) + era * 400 + (*m <= 2);
}

long long field(std::string_view text, std::size_t pos, std::size_t len, long long lo, long long hi,
                const std::string& source, const std::string& place) {
  const long long v = parseInteger(text.substr(pos, len), source, place);
  if (v < lo || v > hi) {
    throw DataError(source, place, fmt::format("a value in [{}, {}]", lo, hi), std::to_string(v));
  }
  return v;
}
}  // namespace

Timestamp Timestamp::fromSeconds(double seconds) {
  Timestamp t;
  t.unix_seconds = static_cast<std::int64_t>(std::floor(seconds));
  t.nanoseconds = static_cast<std::int32_t>(std::llround((seconds - double(t.unix_seconds)) * 1e9));
  if (t.nanoseconds >= 1000000000) {
    t.unix_seconds += 1;
    t.nanoseconds -= 1000000000;
  }
  return t;
}

Timestamp parseTimestamp(std::string_view raw, const std::string& source,
                         const std::string& place) {
  const std::string_view text = trim(raw);
  // YYYY-MM-DD HH:MM:SS[.fraction]
  const bool shape_ok =
      text.size() >= 19 && text[4] == '-' && text[7] == '-' && text[10] == ' ' && text[13] == ':' &&
      text[16] == ':' &&
      (text.size() == 19 || (text[19] == '.' && text.size() > 20 && text.size() <= 29));
  if (!shape_ok) {
    throw DataError(source, place, "a timestamp 'YYYY-MM-DD HH:MM:SS.nnnnnnnnn'",
                    "'" + std::string(text.substr(0, 40)) + "'");
  }
  const long long year = field(text, 0, 4, 1970, 9999, source, place);
  const long long month = field(text, 5, 2, 1, 12, source, place);
  const long long day = field(text, 8, 2, 1, 31, source, place);
  const long long hour = field(text, 11, 2, 0, 23, source, place);
  const long long minute = field(text, 14, 2, 0, 59, source, place);
  const long long second = field(text, 17, 2, 0, 60, source, place);
  Timestamp t;
  t.unix_seconds = daysFromCivil(year, unsigned(month), unsigned(day)) * 86400 + hour * 3600 +
                   minute * 60 + second;
  if (text.size() > 20) {
    const std::string_view fraction = text.substr(20);
    long long nanos = parseInteger(fraction, source, place);
    if (nanos < 0)
      throw DataError(source, place, "digits after the decimal point", std::string(fraction));
    for (std::size_t i = fraction.size(); i < 9; ++i) nanos *= 10;
    t.nanoseconds = static_cast<std::int32_t>(nanos);
  }
  return t;
}

std::string formatTimestamp(const Timestamp& t) {
  const std::int64_t days =
      t.unix_seconds >= 0 ? t.unix_seconds / 86400 : (t.unix_seconds - 86399) / 86400;
  const std::int64_t rest = t.unix_seconds - days * 86400;
  std::int64_t y;
  unsigned m, d;
  civilFromDays(days, &y, &m, &d);
  return fmt::format("{:04d}-{:02d}-{:02d} {:02d}:{:02d}:{:02d}.{:09d}", y, m, d, rest / 3600,
                     (rest / 60) % 60, rest % 60, t.nanoseconds);
}

std::vector<Timestamp> parseTimestamps(std::string_view text, const std::string& source) {
  std::vector<Timestamp> stamps;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    const Timestamp t = parseTimestamp(line.text, source, lineName(line.number));
    // Equal stamps are refused too: a repeated time makes a zero interval, which pairs poses
    // with the wrong partners and divides speeds by zero downstream.
    if (!stamps.empty() && !(t.seconds() > stamps.back().seconds())) {
      throw DataError(source, lineName(line.number),
                      "increasing timestamps (each later than the one before)",
                      formatTimestamp(t) + " after " + formatTimestamp(stamps.back()));
    }
    stamps.push_back(t);
  }
  if (stamps.empty()) throw DataError(source, "", "at least one timestamp", "an empty file");
  return stamps;
}

std::vector<Timestamp> readTimestamps(const std::filesystem::path& path) {
  return parseTimestamps(readTextFile(path), path.string());
}

void writeTimestamps(const std::filesystem::path& path, const std::vector<Timestamp>& stamps) {
  std::string out;
  for (const Timestamp& t : stamps) out += formatTimestamp(t) + "\n";
  writeFileAtomically(path, out);
}

}  // namespace pidloc
