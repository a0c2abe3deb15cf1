#pragma once
// For the fuzz targets whose code under test takes a path (GDAL, cv::imread, a drive folder):
// one scratch folder per fuzzer process, <base>/<prefix><pid> on /dev/shm when there is one,
// removed at exit; the folders of fuzzer processes that are gone (a crash skips atexit) are
// removed first. And the harness's own file writes, which trap on failure (the harness's fault,
// not the code's).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace pidloc::fuzz {

inline std::filesystem::path& scratchFolderPath() {
  static std::filesystem::path path;
  return path;
}

inline const std::filesystem::path& makeScratchFolder(const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path base =
      fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
  for (const fs::directory_entry& entry : fs::directory_iterator(base, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string pid = name.substr(std::min(name.size(), prefix.size()));
    if (name.rfind(prefix, 0) != 0 || pid.empty() || pid.size() > 9 ||
        pid.find_first_not_of("0123456789") != std::string::npos)
      continue;
    std::error_code ignored;
    if (::kill(pid_t(std::stol(pid)), 0) != 0 && errno == ESRCH)
      fs::remove_all(entry.path(), ignored);
  }
  fs::path& folder = scratchFolderPath();
  folder = base / (prefix + std::to_string(getpid()));
  fs::remove_all(folder, ec);
  fs::create_directories(folder);
  std::atexit([] {
    std::error_code ignored;
    std::filesystem::remove_all(scratchFolderPath(), ignored);
  });
  return folder;
}

inline void writeScratchFile(const std::filesystem::path& path, std::string_view contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), std::streamsize(contents.size()));
  if (!out) __builtin_trap();
}

}  // namespace pidloc::fuzz
