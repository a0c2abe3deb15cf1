#pragma once
// Camera images and satellite tiles as files (PNG), through OpenCV.

#include <filesystem>
#include <opencv2/core.hpp>

namespace pidloc {

// Reads a colour image (8-bit BGR). A file that is missing, empty or not an image is a
// DataError; so is one whose size differs from `expected_size` when that is given.
cv::Mat readImage(const std::filesystem::path& path, cv::Size expected_size = cv::Size());
// Writes atomically; the format follows the extension (.png, .jpg).
void writeImage(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace pidloc
