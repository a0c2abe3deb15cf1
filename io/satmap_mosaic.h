#pragma once
// North-up satellite tiles centred on known map points, merged into one raster of the map frame:
// how the cross-view KITTI dataset's satmap/ tiles (512 x 512, centred on each frame's GPS
// point) become the drive-wide orthophoto that the honest protocol and `pidloc run` cut their
// tiles from.
//
// Each output pixel comes from the tile whose centre is nearest to it, sampled bilinearly: the
// tiles overlap by most of their width (a frame every metre or so), and the nearest centre picks
// each tile's middle, with a seam between neighbours rather than the blur an average would give
// where their registrations differ by the GPS error. Pixels no tile reaches stay black, the
// no-data value of the run's tile check.
//
// Tile pixel (u, v), integers at pixel centres, shows map point
//   centre + metres_per_pixel (u - width/2, -(v - height/2))
// as SatelliteTile::mapPointOf says and `pidloc simulate` writes them. Web Mercator tiles are
// north up at their own longitude; the map frame's north turns away from that by the meridian
// convergence, 0.01 degrees a kilometre east or west of the origin at KITTI's latitude, which
// moves a tile's corner by a centimetre and is not corrected.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace pidloc {

class SatmapMosaic {
 public:
  // A raster covering every tile of `tile_size` pixels centred at `centres`, plus `margin_m`
  // on each side, at `metres_per_pixel`, its corners on whole multiples of it.
  SatmapMosaic(const std::vector<Eigen::Vector2d>& centres, cv::Size tile_size,
               double metres_per_pixel, double margin_m);

  // Adds one tile (8-bit BGR, tile_size) centred at map point `centre`.
  void add(const cv::Mat& tile, const Eigen::Vector2d& centre);

  const cv::Mat& image() const { return image_; }        // 8-bit BGR; black where no tile is
  Eigen::Vector2d topLeft() const { return top_left_; }  // map frame, metres
  double metresPerPixel() const { return metres_per_pixel_; }
  double coveredFraction() const;  // of the raster's pixels that some tile reached

 private:
  cv::Size tile_size_;
  double metres_per_pixel_;
  Eigen::Vector2d top_left_;
  cv::Mat image_;
  cv::Mat nearest_;  // CV_32F: squared distance (px^2) to the centre of the tile shown; inf: none
};

}  // namespace pidloc
