#pragma once
// Trajectories in the two formats of the field:
//   KITTI: one pose a line, 12 numbers, the row-major 3x4 [R|t]; no timestamps in the file
//          (they live in times.txt beside it).
//   TUM:   "t x y z qx qy qz qw" a line; '#' starts a comment.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc {

enum class TrajectoryFormat { kKitti, kTum };

struct Trajectory {
  std::vector<double> stamps;  // seconds; empty when the file had none (KITTI)
  std::vector<Pose3> poses;

  std::size_t size() const { return poses.size(); }
  bool empty() const { return poses.empty(); }
  bool hasStamps() const { return stamps.size() == poses.size() && !poses.empty(); }
};

// Parsers take the text and the name to put in errors, so the fuzzers can drive them.
// A rotation that is not orthonormal (|R^T R - I| > 1e-3) is an error; one within that
// tolerance is projected onto SO(3).
Trajectory parseKittiTrajectory(std::string_view text, const std::string& source);
Trajectory parseTumTrajectory(std::string_view text, const std::string& source);
// Detects the format from the first data line (12 numbers: KITTI, 8: TUM).
TrajectoryFormat detectTrajectoryFormat(std::string_view text, const std::string& source);

// Reads a trajectory file; the format is detected unless given. An empty file is an error.
Trajectory readTrajectory(const std::filesystem::path& path,
                          std::optional<TrajectoryFormat> format = std::nullopt);
// Writes atomically. TUM needs stamps; without them the pose index is used as the time.
void writeTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format);

// KITTI's times.txt: one time in seconds a line, increasing (a repeated time is a DataError).
std::vector<double> parseTimes(std::string_view text, const std::string& source);
std::vector<double> readTimes(const std::filesystem::path& path);

std::optional<TrajectoryFormat> parseTrajectoryFormat(std::string_view name);  // "kitti" / "tum"

// One pose as a line of `format` (with its newline); `stamp` is written in TUM only.
std::string formatTrajectoryLine(const Pose3& pose, double stamp, TrajectoryFormat format);

// A trajectory written pose by pose as it is made, each line flushed, so that a process that
// dies keeps the poses it had (pidloc run's online and odometry trajectories). The same text as
// writeTrajectory once every pose is in. DataError naming the file when it cannot be written.
class TrajectoryStream {
 public:
  TrajectoryStream(std::filesystem::path path, TrajectoryFormat format);
  ~TrajectoryStream();
  TrajectoryStream(TrajectoryStream&&) noexcept;
  TrajectoryStream& operator=(TrajectoryStream&&) noexcept;
  void append(const Pose3& pose, double stamp);

 private:
  struct File;
  std::filesystem::path path_;
  TrajectoryFormat format_;
  std::unique_ptr<File> file_;
};

}  // namespace pidloc
