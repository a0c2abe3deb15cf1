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

}  // namespace pidloc
