#include "pidloc/io/oxts.h"

#include <fmt/format.h>

#include <cmath>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {
namespace {
// The real dataformat.txt, line by line (its third acceleration line really says "ay").
constexpr const char* kDataFormat[kOxtsFieldCount] = {
    "lat:   latitude of the oxts-unit (deg)",
    "lon:   longitude of the oxts-unit (deg)",
    "alt:   altitude of the oxts-unit (m)",
    "roll:  roll angle (rad),    0 = level, positive = left side up,      range: -pi   .. +pi",
    "pitch: pitch angle (rad),   0 = level, positive = front down,        range: -pi/2 .. +pi/2",
    "yaw:   heading (rad),       0 = east,  positive = counter clockwise, range: -pi   .. +pi",
    "vn:    velocity towards north (m/s)",
    "ve:    velocity towards east (m/s)",
    "vf:    forward velocity, i.e. parallel to earth-surface (m/s)",
    "vl:    leftward velocity, i.e. parallel to earth-surface (m/s)",
    "vu:    upward velocity, i.e. perpendicular to earth-surface (m/s)",
    "ax:    acceleration in x, i.e. in direction of vehicle front (m/s^2)",
    "ay:    acceleration in y, i.e. in direction of vehicle left (m/s^2)",
    "ay:    acceleration in z, i.e. in direction of vehicle top (m/s^2)",
    "af:    forward acceleration (m/s^2)",
    "al:    leftward acceleration (m/s^2)",
    "au:    upward acceleration (m/s^2)",
    "wx:    angular rate around x (rad/s)",
    "wy:    angular rate around y (rad/s)",
    "wz:    angular rate around z (rad/s)",
    "wf:    angular rate around forward axis (rad/s)",
    "wl:    angular rate around leftward axis (rad/s)",
    "wu:    angular rate around upward axis (rad/s)",
    "pos_accuracy:  velocity accuracy (north/east in m)",
    "vel_accuracy:  velocity accuracy (north/east in m/s)",
    "navstat:       navigation status (see navstat_to_string)",
    "numsats:       number of satellites tracked by primary GPS receiver",
    "posmode:       position mode of primary GPS receiver (see gps_mode_to_string)",
    "velmode:       velocity mode of primary GPS receiver (see gps_mode_to_string)",
    "orimode:       orientation mode of primary GPS receiver (see gps_mode_to_string)",
};

std::vector<double*> doubleFields(OxtsPacket& p) {
  return {&p.lat, &p.lon, &p.alt, &p.roll, &p.pitch, &p.yaw,          &p.vn,          &p.ve, &p.vf,
          &p.vl,  &p.vu,  &p.ax,  &p.ay,   &p.az,    &p.af,           &p.al,          &p.au, &p.wx,
          &p.wy,  &p.wz,  &p.wf,  &p.wl,   &p.wu,    &p.pos_accuracy, &p.vel_accuracy};
}
std::vector<int*> integerFields(OxtsPacket& p) {
  return {&p.navstat, &p.numsats, &p.posmode, &p.velmode, &p.orimode};
}
}  // namespace

const std::vector<std::string>& oxtsFieldNames() {
  static const std::vector<std::string> names = {
      "lat",          "lon",     "alt",     "roll",    "pitch",   "yaw",    "vn", "ve",
      "vf",           "vl",      "vu",      "ax",      "ay",      "az",     "af", "al",
      "au",           "wx",      "wy",      "wz",      "wf",      "wl",     "wu", "pos_accuracy",
      "vel_accuracy", "navstat", "numsats", "posmode", "velmode", "orimode"};
  return names;
}

OxtsPacket parseOxtsPacket(std::string_view text, const std::string& source) {
  std::size_t data_lines = 0;
  std::string_view data;
  std::size_t line_number = 0;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    ++data_lines;
    data = line.text;
    line_number = line.number;
  }
  if (data_lines != 1) {
    throw DataError(source, "", "one line of 30 OXTS values",
                    fmt::format("{} non-empty lines", data_lines));
  }
  const std::vector<std::string_view> tokens = splitWhitespace(data);
  const std::string place = lineName(line_number);
  if (tokens.size() != kOxtsFieldCount) {
    throw DataError(source, place, "30 OXTS values (see dataformat.txt)",
                    std::to_string(tokens.size()));
  }
  OxtsPacket packet;
  const std::vector<double*> doubles = doubleFields(packet);
  const std::vector<int*> integers = integerFields(packet);
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string field_place = place + ", field '" + oxtsFieldNames()[i] + "'";
    if (i < doubles.size()) {
      *doubles[i] = parseDouble(tokens[i], source, field_place);
    } else {
      // KITTI writes the five status fields as integers; accept "4" and also "4.0".
      const double v = parseDouble(tokens[i], source, field_place);
      // The range first: casting a double beyond int's range is undefined (found by fuzzing).
      if (!(std::abs(v) <= 1e9) || v != std::floor(v))
        throw DataError(source, field_place, "an integer", std::string(tokens[i]));
      *integers[i - doubles.size()] = static_cast<int>(v);
    }
  }
  if (packet.lat < -90 || packet.lat > 90 || packet.lon < -180 || packet.lon > 180) {
    throw DataError(source, place, "latitude in [-90, 90] and longitude in [-180, 180] degrees",
                    fmt::format("{}, {}", packet.lat, packet.lon));
  }
  // What a car on a road can read: a packet outside these is a broken file, and taken as it is it
  // gives an infinite or NaN pose that nothing downstream notices (a 1e300 m altitude printed
  // "fused inf m").
  struct Limit {
    std::size_t first, last;  // fields, in file order
    double bound;
    const char* what;
  };
  static const Limit kLimits[] = {
      {3, 5, M_PI + 1e-6, "an angle in [-pi, pi] rad"},
      {6, 10, 100.0, "a speed within 100 m/s"},
      {11, 16, 200.0, "an acceleration within 200 m/s^2"},
      {17, 22, 20.0, "an angular rate within 20 rad/s"},
  };
  if (!(packet.alt >= -1000.0 && packet.alt <= 10000.0)) {
    throw DataError(source, place + ", field 'alt'", "an altitude in [-1000, 10000] m",
                    fmt::format("{}", packet.alt));
  }
  for (const Limit& limit : kLimits) {
    for (std::size_t i = limit.first; i <= limit.last; ++i) {
      const double v = *doubles[i];
      if (!(std::abs(v) <= limit.bound)) {
        throw DataError(source, place + ", field '" + oxtsFieldNames()[i] + "'", limit.what,
                        fmt::format("{}", v));
      }
    }
  }
  return packet;
}

OxtsPacket readOxtsPacket(const std::filesystem::path& path) {
  return parseOxtsPacket(readTextFile(path), path.string());
}

std::string formatOxtsPacket(const OxtsPacket& packet) {
  OxtsPacket copy = packet;
  std::string out;
  for (double* v : doubleFields(copy)) out += fmt::format("{}{}", out.empty() ? "" : " ", *v);
  for (int* v : integerFields(copy)) out += fmt::format(" {}", *v);
  return out;
}

void writeOxtsPacket(const std::filesystem::path& path, const OxtsPacket& packet) {
  writeFileAtomically(path, formatOxtsPacket(packet) + "\n");
}

void checkOxtsDataFormat(const std::filesystem::path& path) {
  const std::string text = readTextFile(path);
  std::size_t field = 0;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    if (field >= kOxtsFieldCount) {
      throw DataError(path.string(), lineName(line.number), "30 field lines", "more");
    }
    const std::string_view expected = kDataFormat[field];
    const std::string_view name = expected.substr(0, expected.find(':'));
    if (trim(line.text).substr(0, name.size() + 1) != std::string(name) + ":") {
      throw DataError(path.string(), lineName(line.number), "field '" + std::string(name) + "'",
                      "'" + std::string(trim(line.text).substr(0, 20)) + "'");
    }
    ++field;
  }
  if (field != kOxtsFieldCount) {
    throw DataError(path.string(), "", "30 field lines", std::to_string(field));
  }
}

void writeOxtsDataFormat(const std::filesystem::path& path) {
  std::string out;
  for (const char* line : kDataFormat) out += std::string(line) + "\n";
  writeFileAtomically(path, out);
}

}  // namespace pidloc
