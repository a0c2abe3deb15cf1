#include "pidloc/pipeline/map_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "pidloc/io/image.h"

namespace pidloc {

void writeTrajectoriesOverMap(const std::filesystem::path& path, const SatelliteMap& map,
                              const std::vector<MapTrack>& tracks,
                              const std::vector<MapMarkers>& markers, const std::string& title,
                              int max_side, double margin_m) {
  Eigen::Vector2d low = Eigen::Vector2d::Constant(INFINITY), high = -low;
  for (const MapTrack& t : tracks) {
    for (const Eigen::Vector2d& p : t.points) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
  }
  if (!low.allFinite()) throw std::invalid_argument("writeTrajectoriesOverMap: no track points");
  low -= Eigen::Vector2d::Constant(margin_m);
  high += Eigen::Vector2d::Constant(margin_m);

  // Crop at the map's resolution, then one resize: every track point maps through `toPixel`.
  const double mpp = map.metresPerPixel();
  const int full_w = std::max(1, int(std::ceil((high.x() - low.x()) / mpp)));
  const int full_h = std::max(1, int(std::ceil((high.y() - low.y()) / mpp)));
  const double scale = std::min(1.0, double(max_side) / std::max(full_w, full_h));
  const int w = std::max(1, int(std::round(full_w * scale)));
  const int h = std::max(1, int(std::round(full_h * scale)));
  const double metres_per_plot_pixel = mpp / scale;
  cv::Mat canvas(h, w, CV_8UC3, cv::Scalar(128, 128, 128));
  // Copy the part of the map inside the crop (the map may not cover all of it).
  const Eigen::Vector2d map_low(map.topLeft().x(), map.bottomRight().y());
  const Eigen::Vector2d map_high(map.bottomRight().x(), map.topLeft().y());
  const Eigen::Vector2d inner_low = low.cwiseMax(map_low), inner_high = high.cwiseMin(map_high);
  const int inner_w = int(std::floor((inner_high.x() - inner_low.x()) / mpp)) - 2;
  const int inner_h = int(std::floor((inner_high.y() - inner_low.y()) / mpp)) - 2;
  auto toPixel = [&](const Eigen::Vector2d& p) {
    return cv::Point2d((p.x() - low.x()) / metres_per_plot_pixel,
                       (high.y() - p.y()) / metres_per_plot_pixel);
  };
  if (inner_w > 2 && inner_h > 2) {
    const Eigen::Vector2d centre = 0.5 * (inner_low + inner_high);
    if (map.covers(centre, inner_w, inner_h)) {
      SatelliteTile tile = map.tileAround(centre, inner_w, inner_h);
      const cv::Point2d a = toPixel(tile.mapPointOf({0.0, 0.0}));
      const cv::Point2d b = toPixel(tile.mapPointOf({double(inner_w), double(inner_h)}));
      const cv::Rect target(cv::Point(int(std::round(a.x)), int(std::round(a.y))),
                            cv::Point(int(std::round(b.x)), int(std::round(b.y))));
      const cv::Rect clipped = target & cv::Rect(0, 0, w, h);
      if (clipped.area() > 0) {
        cv::Mat resized;
        cv::resize(tile.image, resized, target.size(), 0, 0, cv::INTER_AREA);
        resized(clipped - target.tl()).copyTo(canvas(clipped));
      }
    }
  }
  const double font = std::max(0.5, w / 1600.0);
  for (const MapTrack& t : tracks) {
    std::vector<cv::Point> line;
    for (const Eigen::Vector2d& p : t.points) line.push_back(toPixel(p));
    if (line.size() >= 2) {
      // A dark outline keeps light tracks visible on light imagery.
      cv::polylines(canvas, line, false, cv::Scalar(0, 0, 0), t.thickness + 2, cv::LINE_AA);
      cv::polylines(canvas, line, false, t.color, t.thickness, cv::LINE_AA);
    }
  }
  for (const MapMarkers& m : markers) {
    for (const Eigen::Vector2d& p : m.points) {
      cv::circle(canvas, toPixel(p), 4, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
      cv::circle(canvas, toPixel(p), 4, m.color, 1, cv::LINE_AA);
    }
  }
  // Legend and title, top left on a dark box.
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const MapTrack& t : tracks) legend.emplace_back(t.label, t.color);
  for (const MapMarkers& m : markers) legend.emplace_back(m.label, m.color);
  const int line_h = int(28 * font);
  cv::rectangle(canvas,
                cv::Rect(0, 0, int(std::min(w, int(520 * font))),
                         line_h * int(legend.size() + 1) + line_h / 2),
                cv::Scalar(30, 30, 30), cv::FILLED);
  cv::putText(canvas, title, cv::Point(8, line_h), cv::FONT_HERSHEY_SIMPLEX, 0.6 * font,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const int y = line_h * int(i + 2);
    cv::line(canvas, cv::Point(8, y - line_h / 4), cv::Point(40, y - line_h / 4), legend[i].second,
             3, cv::LINE_AA);
    cv::putText(canvas, legend[i].first, cv::Point(48, y), cv::FONT_HERSHEY_SIMPLEX, 0.55 * font,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  // Scale bar, bottom left: the largest 1/2/5 x 10^k metres under a fifth of the width.
  double bar_m = std::pow(10.0, std::floor(std::log10(0.2 * w * metres_per_plot_pixel)));
  for (double f : {5.0, 2.0}) {
    if (bar_m * f <= 0.2 * w * metres_per_plot_pixel) {
      bar_m *= f;
      break;
    }
  }
  const int bar_px = int(std::round(bar_m / metres_per_plot_pixel));
  const cv::Point bar_start(12, h - 16);
  cv::line(canvas, bar_start, bar_start + cv::Point(bar_px, 0), cv::Scalar(0, 0, 0), 6);
  cv::line(canvas, bar_start, bar_start + cv::Point(bar_px, 0), cv::Scalar(255, 255, 255), 2);
  cv::putText(canvas, fmt::format("{:g} m", bar_m), bar_start + cv::Point(bar_px + 8, 6),
              cv::FONT_HERSHEY_SIMPLEX, 0.55 * font, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  writeImage(path, canvas);
}

}  // namespace pidloc
