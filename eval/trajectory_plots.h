#pragma once
// The two pictures of a trajectory evaluation, written as PNG (atomically):
//   bird's-eye view: ground truth and one or more (aligned) estimates, equal aspect;
//   error over distance: APE of each estimate against the distance travelled along the truth.
//
// The bird's-eye plane is the pair of axes along which the positions spread most. That is x-z
// for KITTI's camera frame (x right, y down, z forward: the devkit's own plot) and x-y for
// map-frame (East-North-Up) trajectories, with no flag to get wrong.

#include <filesystem>
#include <string>
#include <vector>

#include "pidloc/geometry/pose.h"

namespace pidloc::eval {

struct PlotPlane {
  int horizontal_axis = 0;  // 0 = x, 1 = y, 2 = z
  int vertical_axis = 1;
};

// The two axes of widest extent (max - min over all points), in x < y < z order.
PlotPlane widestPlane(const std::vector<std::vector<Eigen::Vector3d>>& trajectories);

struct LabelledPositions {
  std::string label;
  std::vector<Eigen::Vector3d> positions;
};

void writeBirdsEyePlot(const std::filesystem::path& path,
                       const std::vector<Eigen::Vector3d>& ground_truth,
                       const std::vector<LabelledPositions>& estimates, const std::string& title);

struct ErrorCurve {
  std::string label;
  std::vector<double> distances_m;  // along the ground truth, one per pose
  std::vector<double> errors_m;     // same length (in the plot's y unit)
};

// Throws std::invalid_argument when a curve's two lists differ in length.
void writeErrorOverDistancePlot(const std::filesystem::path& path,
                                const std::vector<ErrorCurve>& curves, const std::string& title,
                                const std::string& y_label = "APE translation (m)");

}  // namespace pidloc::eval
