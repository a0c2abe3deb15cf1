#pragma once
// Pictures of a simulated drive for people: the LiDAR from above, a satellite tile with the
// vehicle's pose and its LiDAR points laid over it, and the whole satellite map with the drive.

#include <opencv2/core.hpp>
#include <vector>

#include "pidloc/geometry/pose.h"
#include "pidloc/io/point_cloud.h"
#include "pidloc/io/satellite_tile.h"

namespace pidloc::sim {

// Bird's-eye view of a scan: `extent` metres square around the sensor, points coloured by height.
cv::Mat lidarBirdsEye(const PointCloud& cloud, double extent = 80.0, int pixels = 800);

// The tile with the scan projected through `map_from_velodyne` and an arrow at the vehicle's pose.
cv::Mat tileWithPose(const SatelliteTile& tile, const Pose3& map_from_vehicle,
                     const PointCloud& cloud, const Pose3& map_from_velodyne);

// The orthophoto (top-left corner at `top_left`, `mpp`) scaled to at most `max_side` pixels with
// the vehicle's path drawn over it.
cv::Mat mapWithPath(const cv::Mat& ortho, const Eigen::Vector2d& top_left, double mpp,
                    const std::vector<Pose3>& path, int max_side = 1600);

}  // namespace pidloc::sim
