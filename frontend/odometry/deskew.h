#pragma once
// Motion compensation under constant velocity. A spinning LiDAR takes ~0.1 s per sweep; at
// 20 m/s the first and last points of a scan are measured 2 m apart, which smears every wall.

#include <Eigen/Core>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc::odometry {

// Per-point time within the sweep in [0, 1] from the azimuth, for scans (KITTI's HDL-64E) that
// store no per-point time: the sensor turns clockwise seen from above, starting and ending
// behind the vehicle, and is facing forward (the scan's timestamp, when the cameras fire) at 0.5.
std::vector<double> azimuthTimestamps(const std::vector<Eigen::Vector3d>& points);

// Moves every point to where it would have been measured at sweep time 0.5, given the sensor's
// motion over one sweep (`sweep_motion`: pose at time 1 in the frame of the pose at time 0).
// The pose at time s relative to s = 0.5 is Exp((s - 0.5) Log(sweep_motion)) on SE(3); it is
// tabulated at 1024 times instead of evaluated per point (a 120k-point scan would spend more on
// Exp than on ICP; the table's error is below 1/2048 of a sweep's motion).
void deskew(std::vector<Eigen::Vector3d>* points, const std::vector<double>& timestamps,
            const Pose3& sweep_motion);

}  // namespace pidloc::odometry
