#pragma once
// A georeferenced satellite orthophoto stored as a GeoTIFF (through GDAL), north up, from which
// tiles are cut around map-frame positions.
//
// Maps written by pidloc use a local orthographic projection centred on the map's geodetic
// origin (+proj=ortho on WGS84): its easting/northing are exactly the East/North of the
// LocalEnuFrame at that origin for points on the ellipsoid, so the raster's projected
// coordinates *are* the map frame and any GIS tool shows the image in the right place. The
// origin is also stored as metadata (PIDLOC_ORIGIN_LAT / _LON / _ALT). A raster from elsewhere,
// in any CRS, is warped into a map frame on opening (map_frame.h).

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/map_frame.h"
#include "pidloc/io/satellite_tile.h"

class GDALDataset;

namespace pidloc {

class SatelliteMap {
 public:
  // Opens a raster of 3 bands of 8 bits (RGB) or 1 band (grey). Without `into`, the raster's
  // projected coordinates are the map frame: it must be north up with square pixels. With
  // `into`, a raster without pidloc's origin metadata, or at another pixel size, is warped into
  // the requested map frame (map_frame.h). Anything else is a DataError naming the file.
  static SatelliteMap open(const std::filesystem::path& path,
                           const std::optional<MapFrameRequest>& into = std::nullopt);
  // Writes `image` (8-bit BGR) as a tiled, compressed GeoTIFF whose pixel (0, 0) has its
  // top-left corner at map point `top_left` (east, north). Atomic.
  static void write(const std::filesystem::path& path, const cv::Mat& image,
                    const GeodeticPoint& origin, double metres_per_pixel,
                    const Eigen::Vector2d& top_left);

  SatelliteMap(SatelliteMap&&) noexcept;
  SatelliteMap& operator=(SatelliteMap&&) noexcept;
  ~SatelliteMap();

  // A width x height tile centred at `centre` (map frame), at the map's resolution, bilinear.
  // A tile that reaches outside the raster is a DataError (file, the requested centre and the
  // map's extent).
  SatelliteTile tileAround(const Eigen::Vector2d& centre, int width, int height) const;
  bool covers(const Eigen::Vector2d& centre, int width, int height) const;
  // The raster-aligned window under a width x height tile centred at `centre`, one pixel wider
  // for bilinear sampling; its tileAround(centre, width, height) is this map's. A window that
  // reaches outside the raster is the same DataError as tileAround's.
  OrthophotoPatch patchAround(const Eigen::Vector2d& centre, int width, int height) const;
  // The whole raster, 8-bit BGR (pixel (0, 0) at topLeft()).
  cv::Mat image() const;

  double metresPerPixel() const { return metres_per_pixel_; }
  int width() const { return width_; }
  int height() const { return height_; }
  Eigen::Vector2d topLeft() const { return top_left_; }  // map frame, metres
  Eigen::Vector2d bottomRight() const;
  std::optional<GeodeticPoint> origin() const { return origin_; }
  const std::filesystem::path& path() const { return path_; }
  // How the raster became the map: "native" or what was warped from (its CRS and pixel size).
  const std::string& provenance() const { return provenance_; }

 private:
  SatelliteMap() = default;
  // The raster's geometry without its pixels: pixelOf gives raster pixel-index coordinates.
  OrthophotoPatch geometry() const { return {cv::Mat(), top_left_, metres_per_pixel_}; }

  std::filesystem::path path_;
  // The file as opened, and what is read: the file itself, or a warped VRT over it that must be
  // closed first (members are destroyed in reverse order).
  std::unique_ptr<GDALDataset, void (*)(GDALDataset*)> file_{nullptr, nullptr};
  std::unique_ptr<GDALDataset, void (*)(GDALDataset*)> dataset_{nullptr, nullptr};
  std::string provenance_ = "native";
  int width_ = 0, height_ = 0, bands_ = 0;
  double metres_per_pixel_ = 0;
  Eigen::Vector2d top_left_ = Eigen::Vector2d::Zero();
  std::optional<GeodeticPoint> origin_;
};

}  // namespace pidloc
