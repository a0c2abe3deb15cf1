#include "pidloc/io/satmap_mosaic.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace pidloc {

SatmapMosaic::SatmapMosaic(const std::vector<Eigen::Vector2d>& centres, cv::Size tile_size,
                           double metres_per_pixel, double margin_m)
    : tile_size_(tile_size), metres_per_pixel_(metres_per_pixel) {
  if (centres.empty()) throw std::invalid_argument("SatmapMosaic: no tiles");
  if (!(metres_per_pixel > 0.0) || tile_size.width <= 0 || tile_size.height <= 0) {
    throw std::invalid_argument("SatmapMosaic: tiles need a size and a positive pixel size");
  }
  Eigen::Vector2d low = centres.front(), high = centres.front();
  for (const Eigen::Vector2d& c : centres) {
    low = low.cwiseMin(c);
    high = high.cwiseMax(c);
  }
  const Eigen::Vector2d half =
      0.5 * metres_per_pixel * Eigen::Vector2d(tile_size.width, tile_size.height) +
      Eigen::Vector2d::Constant(margin_m);
  const double m = metres_per_pixel;
  const Eigen::Vector2d west_south = ((low - half) / m).array().floor() * m;
  const Eigen::Vector2d east_north = ((high + half) / m).array().ceil() * m;
  top_left_ = {west_south.x(), east_north.y()};
  const Eigen::Vector2d extent = (east_north - west_south) / m;
  const int cols = int(std::lround(extent.x())), rows = int(std::lround(extent.y()));
  constexpr double kMaxPixels = 2e9 / 3;  // a GeoTIFF this size is tens of kilometres of road
  if (double(cols) * rows > kMaxPixels) {
    throw std::invalid_argument(
        fmt::format("SatmapMosaic: tiles spread over {:.0f} x {:.0f} m, too wide for one raster",
                    extent.x() * m, extent.y() * m));
  }
  image_ = cv::Mat::zeros(rows, cols, CV_8UC3);
  nearest_ = cv::Mat(rows, cols, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
}

void SatmapMosaic::add(const cv::Mat& tile, const Eigen::Vector2d& centre) {
  if (tile.type() != CV_8UC3 || tile.size() != tile_size_) {
    throw std::invalid_argument(fmt::format("SatmapMosaic: a {}x{} BGR tile expected, got {}x{}",
                                            tile_size_.width, tile_size_.height, tile.cols,
                                            tile.rows));
  }
  // Output pixel (c, r) shows tile pixel (c + offset.x, r + offset.y) (satmap_mosaic.h).
  const double m = metres_per_pixel_;
  const Eigen::Vector2d offset(tile.cols / 2.0 + 0.5 + (top_left_.x() - centre.x()) / m,
                               tile.rows / 2.0 + 0.5 - (top_left_.y() - centre.y()) / m);
  // The output pixels whose samples lie inside the tile, bilinear neighbours included.
  const int c0 = std::max(0, int(std::ceil(-offset.x())));
  const int r0 = std::max(0, int(std::ceil(-offset.y())));
  const int c1 = std::min(image_.cols, int(std::floor(tile.cols - 1 - offset.x())) + 1);
  const int r1 = std::min(image_.rows, int(std::floor(tile.rows - 1 - offset.y())) + 1);
  if (c1 <= c0 || r1 <= r0) return;
  const cv::Rect window(c0, r0, c1 - c0, r1 - r0);
  const cv::Matx23d shift(1, 0, c0 + offset.x(), 0, 1, r0 + offset.y());
  cv::Mat sampled;
  cv::warpAffine(tile, sampled, shift, window.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  const double du0 = c0 + offset.x() - tile.cols / 2.0, dv0 = r0 + offset.y() - tile.rows / 2.0;
  for (int r = 0; r < window.height; ++r) {
    float* nearest = nearest_.ptr<float>(r0 + r) + c0;
    cv::Vec3b* out = image_.ptr<cv::Vec3b>(r0 + r) + c0;
    const cv::Vec3b* in = sampled.ptr<cv::Vec3b>(r);
    const double dv = dv0 + r;
    for (int c = 0; c < window.width; ++c) {
      const double du = du0 + c;
      const float d2 = float(du * du + dv * dv);
      if (d2 < nearest[c]) {
        nearest[c] = d2;
        out[c] = in[c];
      }
    }
  }
}

double SatmapMosaic::coveredFraction() const {
  const int covered = cv::countNonZero(nearest_ < std::numeric_limits<float>::infinity());
  return double(covered) / double(nearest_.total());
}

}  // namespace pidloc
