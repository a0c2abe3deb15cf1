#pragma once
// A north-up satellite image patch and its pixel <-> map-frame geometry (shared/DESIGN.md:
// u to the East, v to the South, metres per pixel stored with the image).
//
// Pixel-index coordinates (pixel centres at integers): the tile's centre point lies at
// (width / 2, height / 2), as in the cross-view KITTI code (u = x / mpp + 256 for 512 px tiles):
//   u = width / 2 + (east - centre_east) / mpp,   v = height / 2 - (north - centre_north) / mpp.

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace pidloc {

struct SatelliteTile {
  cv::Mat image;                                     // 8-bit BGR
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // map frame (east, north), metres
  double metres_per_pixel = 0.2;

  Eigen::Vector2d pixelOf(const Eigen::Vector2d& map_point) const {
    return {image.cols / 2.0 + (map_point.x() - centre.x()) / metres_per_pixel,
            image.rows / 2.0 - (map_point.y() - centre.y()) / metres_per_pixel};
  }
  Eigen::Vector2d mapPointOf(const Eigen::Vector2d& pixel) const {
    return {centre.x() + (pixel.x() - image.cols / 2.0) * metres_per_pixel,
            centre.y() - (pixel.y() - image.rows / 2.0) * metres_per_pixel};
  }
};

// A raster-aligned piece of a north-up orthophoto: pixel (0, 0)'s top-left corner lies at map
// point `top_left`, pixel centres at integers. SatelliteMap::tileAround cuts through one, and a
// training loop keeps one per frame to cut tiles around many starting poses without going back to
// the file; both cut with tileAround below, so a tile is the same bytes either way.
struct OrthophotoPatch {
  cv::Mat image;  // 8-bit BGR
  Eigen::Vector2d top_left = Eigen::Vector2d::Zero();
  double metres_per_pixel = 0.2;

  // Continuous pixel-index coordinates of a map point.
  Eigen::Vector2d pixelOf(const Eigen::Vector2d& map_point) const {
    return {(map_point.x() - top_left.x()) / metres_per_pixel - 0.5,
            (top_left.y() - map_point.y()) / metres_per_pixel - 0.5};
  }
  // Whether a width x height tile centred at `centre` (map frame) lies inside, with the one more
  // pixel on the far side that bilinear sampling reads.
  bool covers(const Eigen::Vector2d& centre, int width, int height) const;
  // That tile, bilinear; one that does not lie inside is std::out_of_range (callers that can name
  // a file check covers() first).
  SatelliteTile tileAround(const Eigen::Vector2d& centre, int width, int height) const;
};

}  // namespace pidloc
