#include "pidloc/eval/trajectory_plots.h"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>

#include "pidloc/eval/plot_canvas.h"
#include "pidloc/io/image.h"

namespace pidloc::eval {
namespace {
const char* axisName(int axis) {
  return axis == 0 ? "x (m)" : axis == 1 ? "y (m)" : "z (m)";
}

}  // namespace

PlotPlane widestPlane(const std::vector<std::vector<Eigen::Vector3d>>& trajectories) {
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const auto& positions : trajectories) {
    for (const Eigen::Vector3d& p : positions) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
  }
  if (!(high.x() >= low.x())) return {};  // no points: the x-y default
  const Eigen::Vector3d spread = high - low;
  std::array<int, 3> axes = {0, 1, 2};
  // Stable, so that equal spreads (a point, a flat square) keep the x-y default.
  std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return spread[a] > spread[b]; });
  return {std::min(axes[0], axes[1]), std::max(axes[0], axes[1])};
}

void writeBirdsEyePlot(const std::filesystem::path& path,
                       const std::vector<Eigen::Vector3d>& ground_truth,
                       const std::vector<LabelledPositions>& estimates, const std::string& title) {
  std::vector<std::vector<Eigen::Vector3d>> all = {ground_truth};
  for (const LabelledPositions& e : estimates) all.push_back(e.positions);
  const PlotPlane plane = widestPlane(all);

  auto project = [&](const std::vector<Eigen::Vector3d>& positions) {
    std::vector<Eigen::Vector2d> points;
    points.reserve(positions.size());
    for (const Eigen::Vector3d& p : positions) {
      points.emplace_back(p[plane.horizontal_axis], p[plane.vertical_axis]);
    }
    return points;
  };

  PlotSpec spec;
  spec.title = title;
  spec.x_label = axisName(plane.horizontal_axis);
  spec.y_label = axisName(plane.vertical_axis);
  spec.equal_aspect = true;
  spec.series.push_back({"ground truth", project(ground_truth), cv::Scalar(0, 0, 0), 2});
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    spec.series.push_back({estimates[i].label, project(estimates[i].positions), seriesColor(i), 2});
  }
  // Start markers: where an aligned estimate begins is where its drift begins.
  if (!ground_truth.empty()) {
    spec.series.push_back({"", project({ground_truth.front()}), cv::Scalar(0, 0, 0), 4});
  }
  writeImage(path, renderLinePlot(spec));
}

void writeErrorOverDistancePlot(const std::filesystem::path& path,
                                const std::vector<ErrorCurve>& curves, const std::string& title,
                                const std::string& y_label) {
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "distance travelled (m)";
  spec.y_label = y_label;
  spec.height = 600;
  spec.y_from_zero = true;  // errors are magnitudes: curves compare by height above zero
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const ErrorCurve& curve = curves[i];
    if (curve.distances_m.size() != curve.errors_m.size()) {
      throw std::invalid_argument(
          "error curve '" + curve.label + "': " + std::to_string(curve.distances_m.size()) +
          " distances, " + std::to_string(curve.errors_m.size()) + " errors");
    }
    PlotSeries series{curve.label, {}, seriesColor(i), 2};
    for (std::size_t k = 0; k < curve.errors_m.size(); ++k) {
      series.points.emplace_back(curve.distances_m[k], curve.errors_m[k]);
    }
    spec.series.push_back(std::move(series));
  }
  writeImage(path, renderLinePlot(spec));
}

}  // namespace pidloc::eval
