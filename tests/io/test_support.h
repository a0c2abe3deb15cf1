#pragma once
// Helpers shared by the io tests: where the real KITTI files are, and scratch folders.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "frontend/io/data_error.h"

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

// A fresh folder under the system's temp dir, removed when the object goes.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("pidloc_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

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
