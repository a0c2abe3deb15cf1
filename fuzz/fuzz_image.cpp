// libFuzzer target: readImage (io/image.h), the camera-image reader, on arbitrary bytes. OpenCV's
// decoders (libpng, libjpeg, ...) are fuzzed by OSS-Fuzz; here nothing but a DataError may come
// out of pidloc's reader, and an image it returns must be what it promises: non-empty, 8-bit
// BGR, of the expected size when one is asked for. readImage takes a path (cv::imread), so each
// input is written to one file in a per-process folder (on /dev/shm when there is one).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core/utils/logger.hpp>
#include <string>

#include "fuzz/scratch_folder.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/image.h"

namespace fs = std::filesystem;
using pidloc::fuzz::makeScratchFolder;
using pidloc::fuzz::writeScratchFile;

namespace {

const fs::path& inputFile() {
  static const fs::path file = makeScratchFolder("pidloc_fuzz_image.") / "0000000000.png";
  return file;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Quiet decoders: OpenCV logs every rejected file, and so does GDAL, which OpenCV asks about
  // some of them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  setenv("CPL_LOG", "/dev/null", 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  writeScratchFile(inputFile(), {reinterpret_cast<const char*>(data), size});
  // Odd-sized inputs are read as a sequence reads its frames, against the size the camera's
  // calibration gives (the seeds' 16x16); even-sized ones without an expected size.
  const cv::Size expected = size % 2 ? cv::Size(16, 16) : cv::Size();
  try {
    const cv::Mat image = pidloc::readImage(inputFile(), expected);
    if (image.empty() || image.type() != CV_8UC3) __builtin_trap();
    if (!expected.empty() && image.size() != expected) __builtin_trap();
  } catch (const pidloc::DataError&) {
  }
  return 0;
}
