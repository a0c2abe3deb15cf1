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
// The origin of a raster that is in pidloc's map frame: it carries the origin metadata and its
// CRS, if it has one, is the local orthographic projection there (a pidloc map that gdalwarp
// reprojected keeps the metadata but is no longer in the frame).
std::optional<GeodeticPoint> mapFrameOriginOf(GDALDataset* dataset);

// The dataset's CRS as people name it ("EPSG:25832", else the CRS's own name).
std::string crsName(GDALDataset* dataset);

// A raster brought into the map frame at `origin` by GDAL's warper (gdalwarp's library form):
// the local orthographic projection there, north up, pixels of `metres_per_pixel` (0: the size
// GDAL suggests for the source's own resolution) aligned to whole multiples of it. `format` is
// "VRT" (a virtual raster resampled only where it is read) or "MEM" (resampled at once). Float
// rasters get NaN where the source has no data. DataError naming the file when the source has
// no georeference, no CRS, or one PROJ cannot transform into the map frame.
struct WarpRequest {
  GeodeticPoint origin;
  double metres_per_pixel = 0.0;
  const char* format = "VRT";
  bool float_heights = false;  // one Float32 band with NaN for no data (terrain models)
};
Dataset warpIntoMapFrame(GDALDataset* source, const std::string& name, const WarpRequest& request);

}  // namespace pidloc::geotiff
