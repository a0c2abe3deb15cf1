#pragma once
// A georeferenced terrain model (DEM/DTM) stored as a one-band GeoTIFF, north up: the ground's
// height under a map-frame position, for the height factor that holds a vehicle's z.
//
// Samples are heights in the vertical datum of the drive's OXTS altitudes (KITTI: metres, as
// the OXTS packet's `alt`), any numeric GDAL type; the band's no-data value marks holes. The
// raster's projected coordinates are the map frame, as for SatelliteMap, and the file must
// carry pidloc's origin metadata (PIDLOC_ORIGIN_LAT / _LON / _ALT) so that an altitude can be
// turned into the map frame's up coordinate: the map frame is East-North-Up at the origin, a
// plane tangent to the Earth, so
//   z = alt - origin.alt - (e^2 + n^2) / (2 R),   R = 6371 km
// (0.7 m at 3 km from the origin; the choice of R changes it by millimetres).

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>

#include "pidloc/io/geodesy.h"

namespace pidloc {

class ElevationMap {
 public:
  // Reads the whole raster (a drive's DEM at 1 m is a few MB). DataError naming the file for
  // anything but one north-up band with square pixels and origin metadata.
  static ElevationMap open(const std::filesystem::path& path);
  // Writes `altitudes` (CV_32F, NaN = no data) as a GeoTIFF whose pixel (0, 0) has its top-left
  // corner at map point `top_left`. Atomic.
  static void write(const std::filesystem::path& path, const cv::Mat& altitudes,
                    const GeodeticPoint& origin, double metres_per_pixel,
                    const Eigen::Vector2d& top_left);
  // The map-frame altitude <-> z conversion above.
  static double mapHeight(double altitude, const Eigen::Vector2d& east_north,
                          const GeodeticPoint& origin);
  static double altitude(double map_height, const Eigen::Vector2d& east_north,
                         const GeodeticPoint& origin);

  // The terrain's map-frame z under `p` (bilinear between pixel centres) and, when asked, its
  // gradient dz/d(east, north). Nothing outside the raster or next to a no-data sample.
  std::optional<double> heightAt(const Eigen::Vector2d& p,
                                 Eigen::Vector2d* gradient = nullptr) const;

  double metresPerPixel() const { return metres_per_pixel_; }
  Eigen::Vector2d topLeft() const { return top_left_; }
  const GeodeticPoint& origin() const { return origin_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  ElevationMap() = default;

  std::filesystem::path path_;
  cv::Mat altitudes_;  // CV_32F, NaN where there is no data
  double metres_per_pixel_ = 0.0;
  Eigen::Vector2d top_left_ = Eigen::Vector2d::Zero();
  GeodeticPoint origin_;
};

}  // namespace pidloc
