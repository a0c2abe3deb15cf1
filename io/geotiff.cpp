#include "pidloc/io/geotiff.h"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <mutex>
#include <stdexcept>

#include "pidloc/io/data_error.h"

namespace pidloc::geotiff {
namespace {
void closeDataset(GDALDataset* dataset) {
  GDALClose(dataset);
}

std::string localOrthographicWkt(const GeodeticPoint& origin) {
  OGRSpatialReference srs;
  const std::string proj = fmt::format(
      "+proj=ortho +lat_0={:.12f} +lon_0={:.12f} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs",
      origin.lat, origin.lon);
  if (srs.importFromProj4(proj.c_str()) != OGRERR_NONE) {
    throw std::runtime_error("cannot build the local orthographic projection " + proj);
  }
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  std::string out = wkt ? wkt : "";
  CPLFree(wkt);
  return out;
}

std::optional<double> metadataNumber(GDALDataset* dataset, const char* key) {
  const char* value = dataset->GetMetadataItem(key);
  if (!value) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(value, &end);
  if (end == value || !std::isfinite(v)) return std::nullopt;
  return v;
}
}  // namespace

void registerGdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

std::string lastGdalError() {
  const char* message = CPLGetLastErrorMsg();
  return message && *message ? message : "no further detail from GDAL";
}

Dataset openReadOnly(const std::filesystem::path& path) {
  registerGdal();
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw DataError(name, "", "a GeoTIFF file", "no such file");
  GDALDataset* raw = static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly));
  if (!raw) throw DataError(name, "", "a raster GDAL can open (GeoTIFF)", lastGdalError());
  return {raw, closeDataset};
}

Dataset create(const std::filesystem::path& path, const std::filesystem::path& temporary, int width,
               int height, int bands, int gdal_type, const char* photometric) {
  registerGdal();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!driver) throw std::runtime_error("GDAL has no GTiff driver");
  char** options = nullptr;
  options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
  options = CSLSetNameValue(options, "TILED", "YES");
  if (photometric && *photometric) options = CSLSetNameValue(options, "PHOTOMETRIC", photometric);
  GDALDataset* raw = driver->Create(temporary.string().c_str(), width, height, bands,
                                    static_cast<GDALDataType>(gdal_type), options);
  CSLDestroy(options);
  if (!raw) throw DataError(path.string(), "", "a GeoTIFF GDAL can create", lastGdalError());
  return {raw, closeDataset};
}

NorthUp northUpGeoreference(GDALDataset* dataset, const std::string& name) {
  double gt[6];
  if (dataset->GetGeoTransform(gt) != CE_None) {
    throw DataError(name, "geotransform", "a georeferenced raster", "no geotransform");
  }
  if (gt[2] != 0.0 || gt[4] != 0.0 || gt[1] <= 0.0 || gt[5] >= 0.0) {
    throw DataError(
        name, "geotransform", "a north-up raster (no rotation, x east, y south)",
        fmt::format("[{}, {}, {}, {}, {}, {}]", gt[0], gt[1], gt[2], gt[3], gt[4], gt[5]));
  }
  if (std::abs(gt[1] + gt[5]) > 1e-9 * gt[1]) {
    throw DataError(name, "geotransform", "square pixels", fmt::format("{} x {} m", gt[1], -gt[5]));
  }
  return {{gt[0], gt[3]}, gt[1]};
}

void georeference(GDALDataset* dataset, const GeodeticPoint& origin, double metres_per_pixel,
                  const Eigen::Vector2d& top_left) {
  double gt[6] = {top_left.x(), metres_per_pixel, 0.0, top_left.y(), 0.0, -metres_per_pixel};
  dataset->SetGeoTransform(gt);
  dataset->SetProjection(localOrthographicWkt(origin).c_str());
  dataset->SetMetadataItem("PIDLOC_ORIGIN_LAT", fmt::format("{:.12f}", origin.lat).c_str());
  dataset->SetMetadataItem("PIDLOC_ORIGIN_LON", fmt::format("{:.12f}", origin.lon).c_str());
  dataset->SetMetadataItem("PIDLOC_ORIGIN_ALT", fmt::format("{:.6f}", origin.alt).c_str());
}

std::optional<GeodeticPoint> originOf(GDALDataset* dataset) {
  const auto lat = metadataNumber(dataset, "PIDLOC_ORIGIN_LAT");
  const auto lon = metadataNumber(dataset, "PIDLOC_ORIGIN_LON");
  const auto alt = metadataNumber(dataset, "PIDLOC_ORIGIN_ALT");
  if (!lat || !lon) return std::nullopt;
  return GeodeticPoint{*lat, *lon, alt.value_or(0.0)};
}

}  // namespace pidloc::geotiff
