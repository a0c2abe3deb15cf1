#pragma once
// LidarOdometryConfig from a YAML section (configs/odometry.yaml documents every key). Reads
// every key with its type and range; the caller calls ConfigFile::finish() afterwards so that
// a misspelt key is an error instead of a silent default.

#include "pidloc/frontend/odometry/lidar_odometry.h"
#include "pidloc/io/config_reader.h"

namespace pidloc::odometry {

LidarOdometryConfig readOdometryConfig(ConfigSection section,
                                       const LidarOdometryConfig& defaults = {});

}  // namespace pidloc::odometry
