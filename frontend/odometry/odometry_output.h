#pragma once
// The per-frame covariance file of `pidloc odometry --covariances`: one line per frame,
//
//   flags c00 c01 c02 c03 c04 c05 c11 c12 ... c55
//
// `flags` the OdometryFlag bits (1 degenerate, 2 failed, 4 initial), then the 21 entries of the
// upper triangle of the motion covariance, row by row, in the (d_p, d_theta) tangent space of
// geometry/lie.h (m^2, m rad, rad^2). Line k holds the motion from frame k-1 to frame k.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pidloc/frontend/odometry/lidar_odometry.h"

namespace pidloc::odometry {

struct FrameCovariance {
  unsigned flags = 0;
  Matrix6d covariance = Matrix6d::Zero();
};

std::string formatCovarianceLine(const OdometryFrame& frame);
// Atomic (io/atomic_file.h).
void writeCovariances(const std::filesystem::path& path, const std::vector<OdometryFrame>& frames);
// DataError naming the line for anything but 22 numbers or flags outside 0..7; the lower
// triangle is mirrored from the upper one.
std::vector<FrameCovariance> parseCovariances(std::string_view text, const std::string& source);
std::vector<FrameCovariance> readCovariances(const std::filesystem::path& path);

}  // namespace pidloc::odometry
