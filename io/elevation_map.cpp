#include "pidloc/io/elevation_map.h"

#include <fmt/format.h>
#include <gdal_priv.h>

#include <cmath>
#include <limits>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/geotiff.h"

namespace pidloc {
namespace {
constexpr double kEarthRadius = 6371000.0;  // m
}  // namespace

double ElevationMap::mapHeight(double altitude, const Eigen::Vector2d& en,
                               const GeodeticPoint& origin) {
  return altitude - origin.alt - en.squaredNorm() / (2.0 * kEarthRadius);
}

double ElevationMap::altitude(double map_height, const Eigen::Vector2d& en,
                              const GeodeticPoint& origin) {
  return map_height + origin.alt + en.squaredNorm() / (2.0 * kEarthRadius);
}

ElevationMap ElevationMap::open(const std::filesystem::path& path) {
  const std::string name = path.string();
  const geotiff::Dataset dataset = geotiff::openReadOnly(path);
  GDALDataset* raw = dataset.get();
  const geotiff::NorthUp georeference = geotiff::northUpGeoreference(raw, name);
  if (raw->GetRasterCount() != 1) {
    throw DataError(name, "bands", "1 band of terrain heights",
                    std::to_string(raw->GetRasterCount()));
  }
  const std::optional<GeodeticPoint> origin = geotiff::originOf(raw);
  if (!origin) {
    throw DataError(name, "metadata", "PIDLOC_ORIGIN_LAT / _LON / _ALT (the map frame's origin)",
                    "none");
  }
  ElevationMap map;
  map.path_ = path;
  map.metres_per_pixel_ = georeference.metres_per_pixel;
  map.top_left_ = georeference.top_left;
  map.origin_ = *origin;
  const int width = raw->GetRasterXSize(), height = raw->GetRasterYSize();
  map.altitudes_.create(height, width, CV_32F);
  GDALRasterBand* band = raw->GetRasterBand(1);
  if (band->RasterIO(GF_Read, 0, 0, width, height, map.altitudes_.data, width, height, GDT_Float32,
                     0, 0) != CE_None) {
    throw DataError(name, "", "a readable raster", geotiff::lastGdalError());
  }
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  for (int r = 0; r < height; ++r) {
    float* row = map.altitudes_.ptr<float>(r);
    for (int c = 0; c < width; ++c) {
      if ((has_nodata && row[c] == float(nodata)) || !std::isfinite(row[c]))
        row[c] = std::numeric_limits<float>::quiet_NaN();
    }
  }
  return map;
}

void ElevationMap::write(const std::filesystem::path& path, const cv::Mat& altitudes,
                         const GeodeticPoint& origin, double metres_per_pixel,
                         const Eigen::Vector2d& top_left) {
  if (altitudes.empty() || altitudes.type() != CV_32F) {
    throw DataError(path.string(), "", "a CV_32F raster of altitudes to write",
                    "another type or an empty raster");
  }
  if (!(metres_per_pixel > 0.0) || !std::isfinite(metres_per_pixel)) {
    throw DataError(path.string(), "", "a positive metres per pixel",
                    fmt::format("{}", metres_per_pixel));
  }
  writeThroughTemporary(path, [&](const std::filesystem::path& temporary) {
    geotiff::Dataset dataset =
        geotiff::create(path, temporary, altitudes.cols, altitudes.rows, 1, GDT_Float32, "");
    GDALDataset* raw = dataset.get();
    geotiff::georeference(raw, origin, metres_per_pixel, top_left);
    GDALRasterBand* band = raw->GetRasterBand(1);
    constexpr double kNoData = -32768.0;  // the usual DEM no-data value
    band->SetNoDataValue(kNoData);
    cv::Mat out = altitudes.clone();
    out.setTo(kNoData, out != out);  // NaN -> no data
    if (band->RasterIO(GF_Write, 0, 0, out.cols, out.rows, out.data, out.cols, out.rows,
                       GDT_Float32, 0, 0) != CE_None) {
      throw DataError(path.string(), "", "a complete raster write", geotiff::lastGdalError());
    }
    dataset.reset();  // flush and close before the rename
  });
}

std::optional<double> ElevationMap::heightAt(const Eigen::Vector2d& p,
                                             Eigen::Vector2d* gradient) const {
  if (!p.allFinite()) return std::nullopt;
  // Continuous pixel coordinates, pixel centres at integers.
  const double u = (p.x() - top_left_.x()) / metres_per_pixel_ - 0.5;
  const double v = (top_left_.y() - p.y()) / metres_per_pixel_ - 0.5;
  const double c0 = std::floor(u), r0 = std::floor(v);
  if (c0 < 0 || r0 < 0 || c0 + 1 >= altitudes_.cols || r0 + 1 >= altitudes_.rows) {
    return std::nullopt;
  }
  const int c = int(c0), r = int(r0);
  const double fu = u - c0, fv = v - r0;
  const double a = altitudes_.at<float>(r, c), b = altitudes_.at<float>(r, c + 1);
  const double d = altitudes_.at<float>(r + 1, c), e = altitudes_.at<float>(r + 1, c + 1);
  if (!std::isfinite(a + b + d + e)) return std::nullopt;
  const double top = a + (b - a) * fu, bottom = d + (e - d) * fu;
  const double alt = top + (bottom - top) * fv;
  if (gradient) {
    const double d_du = (b - a) * (1 - fv) + (e - d) * fv;
    const double d_dv = bottom - top;
    // East is +u, north is -v; the curvature term's slope, -e/R, is under 1e-3 within 6 km.
    *gradient = Eigen::Vector2d(d_du, -d_dv) / metres_per_pixel_ - p / kEarthRadius;
  }
  return mapHeight(alt, p, origin_);
}

}  // namespace pidloc
