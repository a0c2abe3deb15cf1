#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "pidloc/io/trajectory.h"
#include "tests/support/scratch_dir.h"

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

using pidloc::testing::ScratchDir;

}  // namespace pidloc::sim::testing
