#include "pidloc/io/elevation_map.h"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>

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

namespace {
// Geoid heights N (ellipsoidal = height in the raster's vertical datum + N) on a lattice over
// the map, from PROJ; nothing when the raster's CRS has no vertical datum or PROJ cannot
// convert it (no grid: a "ballpark" conversion, which would be a silent zero, is refused).
struct GeoidHeights {
  cv::Mat lattice;          // CV_64F, kLattice x kLattice over the raster, corners included
  std::string explanation;  // why there are none, when there are none
};
// Geoids vary over tens of kilometres: over a drive's few, a 9 x 9 lattice, interpolated, is
// within a centimetre.
constexpr int kLattice = 9;

GeoidHeights geoidHeights(GDALDataset* file, const ElevationMap& map, const cv::Size& size) {
  const OGRSpatialReference* srs = file->GetSpatialRef();
  if (!srs || !(srs->IsCompound() || srs->IsVertical())) return {{}, "no vertical datum"};
  OGRSpatialReference ellipsoidal;
  ellipsoidal.importFromEPSG(4979);  // WGS 84, latitude, longitude, ellipsoidal height
  ellipsoidal.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformationOptions options;
  options.SetBallparkAllowed(false);
  CPLErrorReset();
  std::unique_ptr<OGRCoordinateTransformation> to_raster(
      OGRCreateCoordinateTransformation(&ellipsoidal, srs, options));
  const std::string crs = srs->GetName() ? srs->GetName() : "its vertical datum";
  if (!to_raster) return {{}, fmt::format("PROJ cannot convert {}", crs)};
  const LocalEnuFrame enu(map.origin());
  GeoidHeights heights;
  heights.lattice.create(kLattice, kLattice, CV_64F);
  const double mpp = map.metresPerPixel();
  for (int r = 0; r < kLattice; ++r) {
    for (int c = 0; c < kLattice; ++c) {
      const Eigen::Vector2d en =
          map.topLeft() + mpp * Eigen::Vector2d(c * (size.width - 1.0) / (kLattice - 1),
                                                -r * (size.height - 1.0) / (kLattice - 1));
      const GeodeticPoint p = enu.toGeodetic({en.x(), en.y(), 0.0});
      double x = p.lon, y = p.lat, z = 0.0;  // on the ellipsoid: the raster's height is -N
      if (!to_raster->Transform(1, &x, &y, &z) || !std::isfinite(z)) {
        return {
            {},
            fmt::format("PROJ has no grid to convert {} at ({:.6f}, {:.6f})", crs, p.lat, p.lon)};
      }
      heights.lattice.at<double>(r, c) = -z;
    }
  }
  return heights;
}

// Samples equal to the band's no-data value, or not finite, become NaN.
void markNoData(GDALRasterBand* band, cv::Mat* heights) {
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  for (int r = 0; r < heights->rows; ++r) {
    float* row = heights->ptr<float>(r);
    for (int c = 0; c < heights->cols; ++c) {
      if ((has_nodata && row[c] == float(nodata)) || !std::isfinite(row[c]))
        row[c] = std::numeric_limits<float>::quiet_NaN();
    }
  }
}
}  // namespace

ElevationMap ElevationMap::open(const std::filesystem::path& path,
                                const std::optional<MapFrameRequest>& into,
                                double height_offset_m) {
  const std::string name = path.string();
  const geotiff::Dataset file = geotiff::openReadOnly(path);
  if (file->GetRasterCount() != 1) {
    throw DataError(name, "bands", "1 band of terrain heights",
                    std::to_string(file->GetRasterCount()));
  }
  // The whole raster is read (and a warp allocates it at once), whatever size a file declares:
  // a sparse GeoTIFF of a few hundred bytes may claim 40000 x 40000 px. 2^27 px (512 MiB of
  // heights) is 11 x 11 km at 1 m, more than a drive's region needs.
  constexpr std::int64_t kMaxPixels = std::int64_t(1) << 27;
  const std::int64_t pixels = std::int64_t(file->GetRasterXSize()) * file->GetRasterYSize();
  if (pixels > kMaxPixels) {
    throw DataError(name, "size",
                    fmt::format("a terrain model of at most {} pixels (crop it to the drive's "
                                "region, e.g. gdal_translate -projwin)",
                                kMaxPixels),
                    fmt::format("{} x {} px", file->GetRasterXSize(), file->GetRasterYSize()));
  }
  ElevationMap map;
  map.path_ = path;
  std::optional<GeodeticPoint> origin =
      into ? geotiff::mapFrameOriginOf(file.get()) : geotiff::originOf(file.get());
  geotiff::Dataset warped{nullptr, nullptr};
  if (!origin && into) {
    geotiff::WarpRequest request;
    request.origin = into->origin;
    request.format = "MEM";
    request.float_heights = true;
    warped = geotiff::warpIntoMapFrame(file.get(), name, request);
    origin = into->origin;
    map.provenance_ =
        fmt::format("warped by GDAL from {} into the map frame", geotiff::crsName(file.get()));
  }
  if (!origin) {
    throw DataError(name, "metadata", "PIDLOC_ORIGIN_LAT / _LON / _ALT (the map frame's origin)",
                    "none");
  }
  GDALDataset* raw = warped ? warped.get() : file.get();
  const geotiff::NorthUp georeference = geotiff::northUpGeoreference(raw, name);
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
  markNoData(band, &map.altitudes_);

  const GeoidHeights geoid = geoidHeights(file.get(), map, map.altitudes_.size());
  if (!geoid.lattice.empty()) {
    cv::Mat per_pixel;
    cv::resize(geoid.lattice, per_pixel, map.altitudes_.size(), 0, 0, cv::INTER_LINEAR);
    per_pixel.convertTo(per_pixel, CV_32F);
    map.altitudes_ += per_pixel;  // NaN stays NaN
    double low = 0, high = 0;
    cv::minMaxLoc(geoid.lattice, &low, &high);
    map.height_reference_ =
        fmt::format("{} converted to WGS84 ellipsoidal heights by PROJ (geoid {:.2f} to {:.2f} m)",
                    file->GetSpatialRef()->GetName(), low, high);
  } else {
    if (height_offset_m != 0.0) map.altitudes_ += height_offset_m;
    map.height_reference_ = fmt::format("{}: heights taken as the drive's altitudes, {:+.2f} m",
                                        geoid.explanation, height_offset_m);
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
