#pragma once
// A small line-plot renderer on OpenCV (the project's only image library): axes with "nice"
// tick values (1, 2, 5 x 10^k) and their labels, axis titles, a legend, and optionally equal
// units per pixel on both axes (a bird's-eye view must not squash a turn into an ellipse).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace pidloc::eval {

struct PlotSeries {
  std::string label;                    // shown in the legend; empty: not listed
  std::vector<Eigen::Vector2d> points;  // data coordinates, drawn as one polyline
  cv::Scalar color{0, 0, 0};            // BGR
  int thickness = 2;
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool equal_aspect = false;
  bool y_from_zero = false;  // the y axis includes 0 (for magnitudes)
  int width = 1000;          // pixels
  int height = 800;
  std::vector<PlotSeries> series;
};

// Draws the plot; throws std::invalid_argument when no series has a point or the size is too
// small for the margins.
cv::Mat renderLinePlot(const PlotSpec& spec);

// Tick positions covering [low, high] at a 1/2/5 x 10^k step, about `target_count` of them.
std::vector<double> niceTicks(double low, double high, int target_count = 6);

// Distinct colours for estimates, in the order of matplotlib's "tab10" (BGR).
cv::Scalar seriesColor(std::size_t index);

}  // namespace pidloc::eval
