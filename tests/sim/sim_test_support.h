#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "frontend/io/trajectory.h"

namespace pidloc::sim::testing {

inline std::filesystem::path sharedData() {
  return PIDLOC_SHARED_DATA;
}
inline Trajectory kitti00() {
  return readTrajectory(sharedData() / "kitti_odometry_gt" / "poses" / "00.txt");
}
inline std::vector<double> kitti00Times() {
  return readTimes(sharedData() / "kitti_odometry_gt" / "times" / "00.txt");
}

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("pidloc_sim_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace pidloc::sim::testing
