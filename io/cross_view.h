#pragma once
// The cross-view KITTI layout of HighlyAccurate (CVPR 2022) and SIBCL (ICRA 2023), reused by
// PIDLoc:  <root>/raw_data/<date>/<drive>/{image_02,oxts,velodyne_points}
//          <root>/satmap/<date>/<drive>/<frame>.png   (512x512, centred on the frame's GPS point)
//          <root>/<split>_files.txt                   (train_files.txt, test1_files.txt, ...)
// Split lines are "<date>/<drive>/<frame>.png" (training) or that name followed by
// "gt_shift_x gt_shift_y theta", each in [-1, 1], scaled by the split's shift ranges
// (20 m, 20 m, 10 degrees in the paper's protocol).

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc {

namespace cross_view {
constexpr int kTileSize = 512;
constexpr int kZoom = 18;
constexpr double kLatitude = 49.015;  // the latitude at which KITTI's tiles were cut
// Metres per pixel of a Web-Mercator tile at zoom `zoom` and `lat_deg`, halved as the
// cross-view code does for its 2x upsampled tiles: 156543.03392 cos(lat) / 2^zoom / 2.
inline double metresPerPixel(double lat_deg = kLatitude, int zoom = kZoom) {
  return 156543.03392 * std::cos(lat_deg * M_PI / 180.0) / std::pow(2.0, zoom) / 2.0;
}
}  // namespace cross_view

struct SplitEntry {
  std::string date;   // 2011_09_26
  std::string drive;  // 2011_09_26_drive_0001_sync
  std::string frame;  // 0000000000 (no extension)
  // The test perturbation, each in [-1, 1]; absent in training splits.
  std::optional<double> shift_x, shift_y, theta;

  std::string name() const { return date + "/" + drive + "/" + frame + ".png"; }
};

std::vector<SplitEntry> parseSplitFile(std::string_view text, const std::string& source);
std::vector<SplitEntry> readSplitFile(const std::filesystem::path& path);
void writeSplitFile(const std::filesystem::path& path, const std::vector<SplitEntry>& entries);

class CrossViewLayout {
 public:
  explicit CrossViewLayout(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path rawDrive(const std::string& date, const std::string& drive) const {
    return root_ / "raw_data" / date / drive;
  }
  std::filesystem::path satelliteTile(const SplitEntry& e) const {
    return root_ / "satmap" / e.date / e.drive / (e.frame + ".png");
  }
  std::filesystem::path groundImage(const SplitEntry& e) const {
    return rawDrive(e.date, e.drive) / "image_02" / "data" / (e.frame + ".png");
  }
  std::filesystem::path splitFile(const std::string& split) const {
    return root_ / (split + "_files.txt");
  }

 private:
  std::filesystem::path root_;
};

}  // namespace pidloc
