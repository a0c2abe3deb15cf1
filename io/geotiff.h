#pragma once
// What SatelliteMap and ElevationMap share about pidloc's GeoTIFFs (through GDAL): registration,
// error text, the north-up georeferencing check, and the local orthographic projection and
// origin metadata every map pidloc writes carries. Internal to io.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "pidloc/io/geodesy.h"

class GDALDataset;

namespace pidloc::geotiff {

using Dataset = std::unique_ptr<GDALDataset, void (*)(GDALDataset*)>;

// GDAL's drivers, registered once; GDAL's own error printing is silenced (errors reach the user
// as DataError).
void registerGdal();
std::string lastGdalError();

// Opens a raster read-only: DataError naming the file when it is missing or not a raster.
Dataset openReadOnly(const std::filesystem::path& path);
// Creates a tiled, DEFLATE-compressed GeoTIFF (`photometric` may be empty).
Dataset create(const std::filesystem::path& path, const std::filesystem::path& temporary, int width,
               int height, int bands, int gdal_type, const char* photometric);

struct NorthUp {
  Eigen::Vector2d top_left = Eigen::Vector2d::Zero();  // map frame, metres
  double metres_per_pixel = 0.0;
};
// The dataset's geotransform, required north up with square pixels; DataError otherwise.
NorthUp northUpGeoreference(GDALDataset* dataset, const std::string& name);
// Geotransform, local orthographic projection at `origin` and pidloc's origin metadata.
void georeference(GDALDataset* dataset, const GeodeticPoint& origin, double metres_per_pixel,
                  const Eigen::Vector2d& top_left);
// PIDLOC_ORIGIN_LAT / _LON / _ALT, when present.
std::optional<GeodeticPoint> originOf(GDALDataset* dataset);

}  // namespace pidloc::geotiff
