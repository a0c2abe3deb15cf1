#include "pidloc/io/image.h"

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"

namespace pidloc {

cv::Mat readImage(const std::filesystem::path& path, cv::Size expected_size) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw DataError(path.string(), "", "an image file", "no such file");
  }
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw DataError(path.string(), "", "a PNG or JPEG image", e.what());
  }
  if (image.empty()) {
    throw DataError(path.string(), "", "a PNG or JPEG image", "a file OpenCV cannot decode");
  }
  if (!expected_size.empty() && image.size() != expected_size) {
    throw DataError(path.string(), "",
                    fmt::format("an image of {}x{} px", expected_size.width, expected_size.height),
                    fmt::format("{}x{} px", image.cols, image.rows));
  }
  return image;
}

void writeImage(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.empty())
    throw DataError(path.string(), "", "a non-empty image to write", "an empty one");
  writeThroughTemporary(path, [&](const std::filesystem::path& temporary) {
    bool ok = false;
    try {
      ok = cv::imwrite(temporary.string(), image);
    } catch (const cv::Exception& e) {
      throw DataError(path.string(), "", "an image OpenCV can encode", e.what());
    }
    if (!ok) throw DataError(path.string(), "", "a written image", "cv::imwrite failed");
  });
}

}  // namespace pidloc
