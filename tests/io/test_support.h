#pragma once
// Helpers shared by the io tests: where the real KITTI files are, and scratch folders.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "pidloc/io/data_error.h"
#include "tests/support/scratch_dir.h"

namespace pidloc::testing {

inline std::filesystem::path sharedData() {
  return PIDLOC_SHARED_DATA;
}
inline std::filesystem::path rawDate() {
  return sharedData() / "kitti_raw_sample" / "2011_09_26";
}
inline std::filesystem::path rawDrive() {
  return rawDate() / "2011_09_26_drive_0001_sync";
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// Runs `f`, expects a DataError, and checks that its message names each of `parts`.
template <typename F>
void expectDataError(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected a DataError";
  } catch (const DataError& e) {
    const std::string message = e.what();
    for (const std::string& part : parts) {
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
  }
}

}  // namespace pidloc::testing
