#include "pidloc/io/sequence.h"

#include <fmt/format.h>

#include <algorithm>

#include "pidloc/io/data_error.h"
#include "pidloc/io/image.h"
#include "pidloc/io/kitti_sequences.h"

namespace pidloc {
namespace fs = std::filesystem;

std::unique_ptr<Sequence> Sequence::open(const fs::path& path, std::size_t max_frames) {
  std::error_code ec;
  if (!fs::is_directory(path, ec))
    throw DataError(path.string(), "", "a sequence folder", "no such folder");
  if (fs::is_directory(path / "velodyne_points", ec) && fs::is_directory(path / "oxts", ec)) {
    return std::make_unique<KittiRawDrive>(path, max_frames);
  }
  if (fs::is_directory(path / "velodyne", ec) && fs::exists(path / "calib.txt", ec)) {
    return std::make_unique<KittiOdometrySequence>(path, max_frames);
  }
  throw DataError(
      path.string(), "",
      "a KITTI raw drive (velodyne_points/, oxts/) or odometry sequence (velodyne/, calib.txt)",
      "neither");
}

PointCloud Sequence::scan(std::size_t frame) const {
  return readVelodyneScan(scan_files_.at(frame));
}

bool Sequence::hasImage(std::size_t frame) const {
  std::error_code ec;
  return frame < image_files_.size() && fs::is_regular_file(image_files_[frame], ec);
}

cv::Mat Sequence::image(std::size_t frame) const {
  return readImage(image_files_.at(frame), camera_.image_size);
}

std::vector<fs::path> listFrames(const fs::path& folder, const std::string& extension) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw DataError(folder.string(), "", "a folder of " + extension + " files", "no such folder");
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == extension)
      files.push_back(entry.path());
  }
  if (ec) throw DataError(folder.string(), "", "a readable folder", ec.message());
  if (files.empty())
    throw DataError(folder.string(), "", "at least one " + extension + " file", "an empty folder");
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace pidloc
