#include "pidloc/io/trajectory.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {
namespace {
constexpr double kRotationTolerance = 1e-3;

bool isDataLine(std::string_view line) {
  const std::string_view t = trim(line);
  return !t.empty() && t.front() != '#';
}

Eigen::Matrix3d checkedRotation(const Eigen::Matrix3d& r, const std::string& source,
                                const std::string& place) {
  if (!isRotation(r, kRotationTolerance)) {
    throw DataError(
        source, place, "an orthonormal rotation with determinant +1",
        fmt::format("|R^T R - I| = {:.3g}, det = {:.6g}",
                    (r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), r.determinant()));
  }
  return nearestRotation(r);
}

void requireNonEmpty(const Trajectory& t, const std::string& source) {
  if (t.empty()) throw DataError(source, "", "at least one pose", "none");
}
}  // namespace

Trajectory parseKittiTrajectory(std::string_view text, const std::string& source) {
  Trajectory trajectory;
  for (const TextLine& line : splitLines(text)) {
    if (!isDataLine(line.text)) continue;
    const std::string place = lineName(line.number);
    const std::vector<double> v = parseDoubles(line.text, 12, source, place);
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    Pose3 pose = Pose3::Identity();
    pose.linear() = checkedRotation(r, source, place);
    pose.translation() << v[3], v[7], v[11];
    trajectory.poses.push_back(pose);
  }
  requireNonEmpty(trajectory, source);
  return trajectory;
}

Trajectory parseTumTrajectory(std::string_view text, const std::string& source) {
  Trajectory trajectory;
  for (const TextLine& line : splitLines(text)) {
    if (!isDataLine(line.text)) continue;
    const std::string place = lineName(line.number);
    const std::vector<double> v = parseDoubles(line.text, 8, source, place);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > kRotationTolerance) {
      throw DataError(source, place, "a unit quaternion (qx qy qz qw)",
                      fmt::format("norm {:.6g}", norm));
    }
    // Equal stamps are refused too: a repeated time pairs the poses after it with nothing.
    if (!trajectory.stamps.empty() && !(v[0] > trajectory.stamps.back())) {
      throw DataError(source, place, "increasing timestamps (each later than the one before)",
                      fmt::format("{} after {}", v[0], trajectory.stamps.back()));
    }
    Pose3 pose = Pose3::Identity();
    pose.linear() = q.normalized().toRotationMatrix();
    pose.translation() << v[1], v[2], v[3];
    trajectory.stamps.push_back(v[0]);
    trajectory.poses.push_back(pose);
  }
  requireNonEmpty(trajectory, source);
  return trajectory;
}

TrajectoryFormat detectTrajectoryFormat(std::string_view text, const std::string& source) {
  for (const TextLine& line : splitLines(text)) {
    if (!isDataLine(line.text)) continue;
    const std::size_t columns = splitWhitespace(line.text).size();
    if (columns == 12) return TrajectoryFormat::kKitti;
    if (columns == 8) return TrajectoryFormat::kTum;
    throw DataError(source, lineName(line.number),
                    "12 numbers (KITTI) or 8 numbers (TUM: t x y z qx qy qz qw)",
                    std::to_string(columns));
  }
  throw DataError(source, "", "at least one pose", "an empty file");
}

Trajectory readTrajectory(const std::filesystem::path& path,
                          std::optional<TrajectoryFormat> format) {
  const std::string text = readTextFile(path);
  const std::string source = path.string();
  const TrajectoryFormat f = format ? *format : detectTrajectoryFormat(text, source);
  return f == TrajectoryFormat::kKitti ? parseKittiTrajectory(text, source)
                                       : parseTumTrajectory(text, source);
}

void writeTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format) {
  if (!trajectory.stamps.empty() && trajectory.stamps.size() != trajectory.poses.size()) {
    throw DataError(
        path.string(), "", "one timestamp per pose",
        fmt::format("{} stamps for {} poses", trajectory.stamps.size(), trajectory.poses.size()));
  }
  std::string out;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const double stamp = trajectory.hasStamps() ? trajectory.stamps[i] : double(i);
    out += formatTrajectoryLine(trajectory.poses[i], stamp, format);
  }
  writeFileAtomically(path, out);
}

std::string formatTrajectoryLine(const Pose3& p, double stamp, TrajectoryFormat format) {
  const Eigen::Matrix3d r = p.linear();
  const Eigen::Vector3d t = p.translation();
  if (format == TrajectoryFormat::kKitti) {
    return fmt::format(
        "{:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e}\n",
        r(0, 0), r(0, 1), r(0, 2), t.x(), r(1, 0), r(1, 1), r(1, 2), t.y(), r(2, 0), r(2, 1),
        r(2, 2), t.z());
  }
  const Eigen::Quaterniond q(r);
  return fmt::format("{:.9f} {:.9f} {:.9f} {:.9f} {:.12f} {:.12f} {:.12f} {:.12f}\n", stamp, t.x(),
                     t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
}

struct TrajectoryStream::File {
  std::ofstream out;
};

TrajectoryStream::TrajectoryStream(std::filesystem::path path, TrajectoryFormat format)
    : path_(std::move(path)), format_(format), file_(std::make_unique<File>()) {
  file_->out.open(path_, std::ios::binary | std::ios::trunc);
  if (!file_->out) throw DataError(path_.string(), "", "a file that can be written", "cannot open");
}
TrajectoryStream::~TrajectoryStream() = default;
TrajectoryStream::TrajectoryStream(TrajectoryStream&&) noexcept = default;
TrajectoryStream& TrajectoryStream::operator=(TrajectoryStream&&) noexcept = default;

void TrajectoryStream::append(const Pose3& pose, double stamp) {
  file_->out << formatTrajectoryLine(pose, stamp, format_) << std::flush;
  if (!file_->out)
    throw DataError(path_.string(), "", "a file that can be written", "write failed");
}

std::vector<double> parseTimes(std::string_view text, const std::string& source) {
  std::vector<double> times;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    const std::string place = lineName(line.number);
    const double t = parseDoubles(line.text, 1, source, place).front();
    if (!times.empty() && !(t > times.back())) {
      throw DataError(source, place, "increasing times (each later than the one before)",
                      fmt::format("{} after {}", t, times.back()));
    }
    times.push_back(t);
  }
  if (times.empty()) throw DataError(source, "", "at least one time", "none");
  return times;
}

std::vector<double> readTimes(const std::filesystem::path& path) {
  return parseTimes(readTextFile(path), path.string());
}

std::optional<TrajectoryFormat> parseTrajectoryFormat(std::string_view name) {
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "tum") return TrajectoryFormat::kTum;
  return std::nullopt;
}

}  // namespace pidloc
