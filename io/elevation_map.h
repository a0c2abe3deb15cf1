#pragma once
// A georeferenced terrain model (DEM/DTM), a one-band raster: the ground's
// height under a map-frame position, for the height factor that holds a vehicle's z.
//
// The map frame is East-North-Up at an origin, a plane tangent to the Earth, so an altitude
// becomes the frame's up coordinate as
//   z = alt - origin.alt - (e^2 + n^2) / (2 R),   R = 6371 km
// (0.7 m at 3 km from the origin; the choice of R changes it by millimetres).
//
// Heights must end up in the datum of the drive's altitudes, which pidloc takes as heights above
// the WGS84 ellipsoid (GeodeticPoint). A raster whose CRS names a vertical datum (a compound CRS
// such as ETRS89 / UTM 32N + EGM96 height) is converted to ellipsoidal heights by PROJ, with its
// geoid grid, where PROJ has that grid. Otherwise the heights are taken as the drive's own, plus
// a stated offset; heightReference() says which was done, so that a run can state it.
//
// pidloc's own DEMs are in the map frame and carry its origin (PIDLOC_ORIGIN_*). Any other
// raster GDAL reads, in any CRS, is warped into a requested map frame (map_frame.h).

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/map_frame.h"

namespace pidloc {

class ElevationMap {
 public:
  // Reads the whole raster (a drive's DEM at 1 m is a few MB): one band of heights, any numeric
  // type. Without `into` it must be pidloc's own (north up, square pixels, origin metadata);
  // with it, any other raster is warped into the requested frame at its own resolution.
  // `height_offset_m` is added to heights that PROJ does not convert. DataError naming the file
  // for anything else.
  static ElevationMap open(const std::filesystem::path& path,
                           const std::optional<MapFrameRequest>& into = std::nullopt,
                           double height_offset_m = 0.0);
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
  // How the raster became the map ("native" or what it was warped from), and what its heights
  // were taken as.
  const std::string& provenance() const { return provenance_; }
  const std::string& heightReference() const { return height_reference_; }

 private:
  ElevationMap() = default;

  std::filesystem::path path_;
  cv::Mat altitudes_;  // CV_32F, NaN where there is no data
  double metres_per_pixel_ = 0.0;
  Eigen::Vector2d top_left_ = Eigen::Vector2d::Zero();
  GeodeticPoint origin_;
  std::string provenance_ = "native";
  std::string height_reference_;
};

}  // namespace pidloc
