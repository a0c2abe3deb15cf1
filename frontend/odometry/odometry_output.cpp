#include "pidloc/frontend/odometry/odometry_output.h"

#include <cmath>
#include <cstdio>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc::odometry {

std::string formatCovarianceLine(const OdometryFrame& frame) {
  std::string line = std::to_string(frame.flags);
  char number[32];
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) {
      // 10 significant digits: the inverse of a well-conditioned matrix survives the round trip.
      std::snprintf(number, sizeof number, " %.10g", frame.covariance(r, c));
      line += number;
    }
  }
  return line;
}

void writeCovariances(const std::filesystem::path& path, const std::vector<OdometryFrame>& frames) {
  writeFileAtomically(path, [&](std::ostream& out) {
    for (const OdometryFrame& frame : frames) out << formatCovarianceLine(frame) << '\n';
  });
}

std::vector<FrameCovariance> parseCovariances(std::string_view text, const std::string& source) {
  std::vector<FrameCovariance> frames;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    const std::vector<double> v = parseDoubles(line.text, 22, source, lineName(line.number));
    if (v[0] < 0 || v[0] > 7 || v[0] != std::floor(v[0])) {
      throw DataError(source, lineName(line.number), "flags 0..7", std::to_string(v[0]));
    }
    FrameCovariance frame;
    frame.flags = static_cast<unsigned>(v[0]);
    int k = 1;
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c) frame.covariance(r, c) = frame.covariance(c, r) = v[k++];
    }
    frames.push_back(frame);
  }
  return frames;
}

std::vector<FrameCovariance> readCovariances(const std::filesystem::path& path) {
  return parseCovariances(readTextFile(path), path.string());
}

}  // namespace pidloc::odometry
