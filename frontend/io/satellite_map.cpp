#include "frontend/io/satellite_map.h"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "frontend/io/atomic_file.h"
#include "frontend/io/data_error.h"

namespace pidloc {
namespace {
void registerGdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);  // errors reach the user as DataError instead
  });
}

void closeDataset(GDALDataset* dataset) {
  GDALClose(dataset);
}

std::string lastGdalError() {
  const char* message = CPLGetLastErrorMsg();
  return message && *message ? message : "no further detail from GDAL";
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

SatelliteMap::SatelliteMap(SatelliteMap&&) noexcept = default;
SatelliteMap& SatelliteMap::operator=(SatelliteMap&&) noexcept = default;
SatelliteMap::~SatelliteMap() = default;

SatelliteMap SatelliteMap::open(const std::filesystem::path& path) {
  registerGdal();
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw DataError(name, "", "a GeoTIFF file", "no such file");
  GDALDataset* raw = static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly));
  if (!raw) throw DataError(name, "", "a raster GDAL can open (GeoTIFF)", lastGdalError());
  SatelliteMap map;
  map.path_ = path;
  map.dataset_ = {raw, closeDataset};

  double gt[6];
  if (raw->GetGeoTransform(gt) != CE_None) {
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
  map.width_ = raw->GetRasterXSize();
  map.height_ = raw->GetRasterYSize();
  map.bands_ = raw->GetRasterCount();
  if (map.bands_ != 3 && map.bands_ != 1) {
    throw DataError(name, "bands", "3 bands (RGB) or 1 band (grey)", std::to_string(map.bands_));
  }
  for (int b = 1; b <= map.bands_; ++b) {
    if (raw->GetRasterBand(b)->GetRasterDataType() != GDT_Byte) {
      throw DataError(name, fmt::format("band {}", b), "8-bit samples",
                      GDALGetDataTypeName(raw->GetRasterBand(b)->GetRasterDataType()));
    }
  }
  map.metres_per_pixel_ = gt[1];
  map.top_left_ = {gt[0], gt[3]};
  const auto lat = metadataNumber(raw, "PIDLOC_ORIGIN_LAT");
  const auto lon = metadataNumber(raw, "PIDLOC_ORIGIN_LON");
  const auto alt = metadataNumber(raw, "PIDLOC_ORIGIN_ALT");
  if (lat && lon) map.origin_ = GeodeticPoint{*lat, *lon, alt.value_or(0.0)};
  return map;
}

void SatelliteMap::write(const std::filesystem::path& path, const cv::Mat& image,
                         const GeodeticPoint& origin, double metres_per_pixel,
                         const Eigen::Vector2d& top_left) {
  registerGdal();
  if (image.empty() || image.type() != CV_8UC3) {
    throw DataError(path.string(), "", "an 8-bit BGR image to write",
                    "another type or an empty image");
  }
  if (!(metres_per_pixel > 0.0) || !std::isfinite(metres_per_pixel)) {
    throw DataError(path.string(), "", "a positive metres per pixel",
                    fmt::format("{}", metres_per_pixel));
  }
  writeThroughTemporary(path, [&](const std::filesystem::path& temporary) {
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!driver) throw std::runtime_error("GDAL has no GTiff driver");
    char** options = nullptr;
    options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
    options = CSLSetNameValue(options, "TILED", "YES");
    options = CSLSetNameValue(options, "PHOTOMETRIC", "RGB");
    GDALDataset* raw =
        driver->Create(temporary.string().c_str(), image.cols, image.rows, 3, GDT_Byte, options);
    CSLDestroy(options);
    if (!raw) throw DataError(path.string(), "", "a GeoTIFF GDAL can create", lastGdalError());
    std::unique_ptr<GDALDataset, void (*)(GDALDataset*)> dataset(raw, closeDataset);
    double gt[6] = {top_left.x(), metres_per_pixel, 0.0, top_left.y(), 0.0, -metres_per_pixel};
    raw->SetGeoTransform(gt);
    raw->SetProjection(localOrthographicWkt(origin).c_str());
    raw->SetMetadataItem("PIDLOC_ORIGIN_LAT", fmt::format("{:.12f}", origin.lat).c_str());
    raw->SetMetadataItem("PIDLOC_ORIGIN_LON", fmt::format("{:.12f}", origin.lon).c_str());
    raw->SetMetadataItem("PIDLOC_ORIGIN_ALT", fmt::format("{:.6f}", origin.alt).c_str());
    cv::Mat continuous = image.isContinuous() ? image : image.clone();
    int band_map[3] = {3, 2, 1};  // OpenCV's BGR into GeoTIFF's RGB
    if (raw->RasterIO(GF_Write, 0, 0, image.cols, image.rows, continuous.data, image.cols,
                      image.rows, GDT_Byte, 3, band_map, 3, 3 * image.cols, 1) != CE_None) {
      throw DataError(path.string(), "", "a complete raster write", lastGdalError());
    }
    dataset.reset();  // flush and close before the rename
  });
}

Eigen::Vector2d SatelliteMap::bottomRight() const {
  return top_left_ + Eigen::Vector2d(width_ * metres_per_pixel_, -height_ * metres_per_pixel_);
}

Eigen::Vector2d SatelliteMap::rasterPixelOf(const Eigen::Vector2d& p) const {
  return {(p.x() - top_left_.x()) / metres_per_pixel_ - 0.5,
          (top_left_.y() - p.y()) / metres_per_pixel_ - 0.5};
}

bool SatelliteMap::covers(const Eigen::Vector2d& centre, int width, int height) const {
  if (width <= 0 || height <= 0 || !centre.allFinite()) return false;
  // Raster pixel of the tile's pixel (0, 0); bilinear needs one more pixel on the far side.
  const Eigen::Vector2d first = rasterPixelOf(centre) - Eigen::Vector2d(width / 2.0, height / 2.0) +
                                Eigen::Vector2d(0.0, 0.0);
  const double x0 = std::floor(first.x()), y0 = std::floor(first.y());
  return x0 >= 0 && y0 >= 0 && x0 + width + 1 <= width_ && y0 + height + 1 <= height_;
}

SatelliteTile SatelliteMap::tileAround(const Eigen::Vector2d& centre, int width, int height) const {
  if (!covers(centre, width, height)) {
    const Eigen::Vector2d br = bottomRight();
    throw DataError(
        path_.string(),
        fmt::format("tile {}x{} px centred at ({:.2f}, {:.2f}) m", width, height, centre.x(),
                    centre.y()),
        fmt::format(
            "a tile inside the map's extent east [{:.2f}, {:.2f}] m, north [{:.2f}, {:.2f}] m",
            top_left_.x(), br.x(), br.y(), top_left_.y()),
        "one reaching outside it");
  }
  // Tile pixel (u, v) sits at raster pixel first + (u, v): read the covering window once, then
  // shift it by the sub-pixel remainder.
  const Eigen::Vector2d first = rasterPixelOf(centre) - Eigen::Vector2d(width / 2.0, height / 2.0);
  const int x0 = static_cast<int>(std::floor(first.x())),
            y0 = static_cast<int>(std::floor(first.y()));
  const int window_w = width + 1, window_h = height + 1;
  cv::Mat window(window_h, window_w, bands_ == 3 ? CV_8UC3 : CV_8UC1);
  int band_map[3] = {3, 2, 1};
  int grey_band[1] = {1};
  if (dataset_->RasterIO(GF_Read, x0, y0, window_w, window_h, window.data, window_w, window_h,
                         GDT_Byte, bands_, bands_ == 3 ? band_map : grey_band, bands_,
                         bands_ * window_w, 1) != CE_None) {
    throw DataError(path_.string(),
                    fmt::format("window ({}, {}) {}x{} px", x0, y0, window_w, window_h),
                    "a readable raster", lastGdalError());
  }
  if (bands_ == 1) cv::cvtColor(window, window, cv::COLOR_GRAY2BGR);
  const cv::Matx23d shift(1, 0, first.x() - x0, 0, 1, first.y() - y0);
  SatelliteTile tile;
  cv::warpAffine(window, tile.image, shift, cv::Size(width, height),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  tile.centre = centre;
  tile.metres_per_pixel = metres_per_pixel_;
  return tile;
}

cv::Mat SatelliteMap::image() const {
  cv::Mat raster(height_, width_, bands_ == 3 ? CV_8UC3 : CV_8UC1);
  int band_map[3] = {3, 2, 1};
  int grey_band[1] = {1};
  if (dataset_->RasterIO(GF_Read, 0, 0, width_, height_, raster.data, width_, height_, GDT_Byte,
                         bands_, bands_ == 3 ? band_map : grey_band, bands_, bands_ * width_,
                         1) != CE_None) {
    throw DataError(path_.string(), "", "a readable raster", lastGdalError());
  }
  if (bands_ == 1) cv::cvtColor(raster, raster, cv::COLOR_GRAY2BGR);
  return raster;
}

}  // namespace pidloc
