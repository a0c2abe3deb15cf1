#include "pidloc/io/satellite_map.h"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/geotiff.h"

namespace pidloc {
using geotiff::lastGdalError;

SatelliteMap::SatelliteMap(SatelliteMap&&) noexcept = default;
SatelliteMap& SatelliteMap::operator=(SatelliteMap&&) noexcept = default;
SatelliteMap::~SatelliteMap() = default;

namespace {
// Whether a raster opened with a request must be warped: it has no frame of its own, or its
// pixels are not the requested size. A relative difference of 1e-4 scales a 512 px tile by
// 0.05 px, which no model sees; resampling for it would only blur.
bool needsWarp(GDALDataset* raw, const MapFrameRequest& into) {
  if (!geotiff::mapFrameOriginOf(raw)) return true;
  double gt[6];
  if (raw->GetGeoTransform(gt) != CE_None || gt[2] != 0.0 || gt[4] != 0.0) return true;
  return into.metres_per_pixel > 0.0 && std::abs(gt[1] / into.metres_per_pixel - 1.0) > 1e-4;
}

// "0.2 x 0.2 metre": the source's pixel size in its CRS's units (Web Mercator's metres are not
// ground metres; geographic rasters are in degrees).
std::string pixelSize(GDALDataset* raw) {
  double gt[6];
  if (raw->GetGeoTransform(gt) != CE_None) return "no geotransform";
  const OGRSpatialReference* srs = raw->GetSpatialRef();
  const char* unit = nullptr;
  if (srs && srs->IsGeographic()) {
    srs->GetAngularUnits(&unit);
  } else if (srs) {
    srs->GetLinearUnits(&unit);
  }
  return fmt::format("{:.4g} x {:.4g} {}", std::hypot(gt[1], gt[4]), std::hypot(gt[2], gt[5]),
                     unit ? unit : "units");
}
}  // namespace

SatelliteMap SatelliteMap::open(const std::filesystem::path& path,
                                const std::optional<MapFrameRequest>& into) {
  const std::string name = path.string();
  SatelliteMap map;
  map.path_ = path;
  map.file_ = geotiff::openReadOnly(path);
  GDALDataset* file = map.file_.get();
  const int bands = file->GetRasterCount();
  if (bands != 1 && bands != 3 && bands != 4) {
    throw DataError(name, "bands", "3 bands (RGB), 4 (RGB and alpha or near infrared) or 1 (grey)",
                    std::to_string(bands));
  }
  for (int b = 1; b <= bands; ++b) {
    if (file->GetRasterBand(b)->GetRasterDataType() != GDT_Byte) {
      throw DataError(name, fmt::format("band {}", b), "8-bit samples",
                      GDALGetDataTypeName(file->GetRasterBand(b)->GetRasterDataType()));
    }
  }
  map.bands_ = bands == 1 ? 1 : 3;  // a fourth band is not read
  if (into && needsWarp(file, *into)) {
    // A pidloc map at another pixel size keeps its own frame; a raster from elsewhere takes the
    // requested one.
    geotiff::WarpRequest request;
    request.origin = geotiff::mapFrameOriginOf(file).value_or(into->origin);
    request.metres_per_pixel = into->metres_per_pixel;
    map.dataset_ = geotiff::warpIntoMapFrame(file, name, request);
    map.origin_ = request.origin;
    map.provenance_ =
        fmt::format("warped by GDAL from {} ({} pixels) into the map frame at {:.5f} m",
                    geotiff::crsName(file), pixelSize(file), request.metres_per_pixel);
  } else {
    map.dataset_ = {file, [](GDALDataset*) {}};  // the file itself; file_ closes it
    map.origin_ = geotiff::originOf(file);
  }
  GDALDataset* raw = map.dataset_.get();
  const geotiff::NorthUp georeference = geotiff::northUpGeoreference(raw, name);
  map.width_ = raw->GetRasterXSize();
  map.height_ = raw->GetRasterYSize();
  map.metres_per_pixel_ = georeference.metres_per_pixel;
  map.top_left_ = georeference.top_left;
  return map;
}

void SatelliteMap::write(const std::filesystem::path& path, const cv::Mat& image,
                         const GeodeticPoint& origin, double metres_per_pixel,
                         const Eigen::Vector2d& top_left) {
  if (image.empty() || image.type() != CV_8UC3) {
    throw DataError(path.string(), "", "an 8-bit BGR image to write",
                    "another type or an empty image");
  }
  if (!(metres_per_pixel > 0.0) || !std::isfinite(metres_per_pixel)) {
    throw DataError(path.string(), "", "a positive metres per pixel",
                    fmt::format("{}", metres_per_pixel));
  }
  writeThroughTemporary(path, [&](const std::filesystem::path& temporary) {
    geotiff::Dataset dataset =
        geotiff::create(path, temporary, image.cols, image.rows, 3, GDT_Byte, "RGB");
    GDALDataset* raw = dataset.get();
    geotiff::georeference(raw, origin, metres_per_pixel, top_left);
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

namespace {
// Raster pixel of a tile's pixel (0, 0): the tile's centre point sits at its (width/2, height/2).
Eigen::Vector2d firstPixel(const OrthophotoPatch& raster, const Eigen::Vector2d& centre, int width,
                           int height) {
  return raster.pixelOf(centre) - Eigen::Vector2d(width / 2.0, height / 2.0);
}

// The whole pixel a tile's first pixel falls in. A patch read for exactly one tile has that
// tile's first pixel at 0 up to rounding (its top_left is computed), which must not count as
// pixel -1; warpAffine's 1/32 px weights never see the difference.
Eigen::Vector2i firstWholePixel(const Eigen::Vector2d& first) {
  constexpr double kRounding = 1e-6;
  return {int(std::floor(first.x() + kRounding)), int(std::floor(first.y() + kRounding))};
}

// Whether a width x height tile whose first pixel is `first`, and the one more pixel on the far
// side that bilinear sampling reads, lies inside a raster of cols x rows pixels.
bool windowInside(const Eigen::Vector2d& first, int width, int height, int cols, int rows) {
  if (width <= 0 || height <= 0 || !first.allFinite()) return false;
  const Eigen::Vector2i p = firstWholePixel(first);
  return p.x() >= 0 && p.y() >= 0 && p.x() + width + 1 <= cols && p.y() + height + 1 <= rows;
}
}  // namespace

bool OrthophotoPatch::covers(const Eigen::Vector2d& centre, int width, int height) const {
  return windowInside(firstPixel(*this, centre, width, height), width, height, image.cols,
                      image.rows);
}

SatelliteTile OrthophotoPatch::tileAround(const Eigen::Vector2d& centre, int width,
                                          int height) const {
  if (!covers(centre, width, height)) {
    throw std::out_of_range(
        fmt::format("OrthophotoPatch: a {}x{} tile at ({:.2f}, {:.2f}) m "
                    "reaches outside the {}x{} px patch",
                    width, height, centre.x(), centre.y(), image.cols, image.rows));
  }
  // Tile pixel (u, v) samples patch pixel first + (u, v). warpAffine's fixed-point weights depend
  // only on the sub-pixel part, so any patch holding the window gives the same bytes.
  const Eigen::Vector2d first = firstPixel(*this, centre, width, height);
  const cv::Matx23d shift(1, 0, first.x(), 0, 1, first.y());
  SatelliteTile tile;
  cv::warpAffine(image, tile.image, shift, cv::Size(width, height),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  tile.centre = centre;
  tile.metres_per_pixel = metres_per_pixel;
  return tile;
}

bool SatelliteMap::covers(const Eigen::Vector2d& centre, int width, int height) const {
  return windowInside(firstPixel(geometry(), centre, width, height), width, height, width_,
                      height_);
}

OrthophotoPatch SatelliteMap::patchAround(const Eigen::Vector2d& centre, int width,
                                          int height) const {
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
  const Eigen::Vector2i first = firstWholePixel(firstPixel(geometry(), centre, width, height));
  const int x0 = first.x(), y0 = first.y();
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
  return {window, top_left_ + metres_per_pixel_ * Eigen::Vector2d(x0, -y0), metres_per_pixel_};
}

SatelliteTile SatelliteMap::tileAround(const Eigen::Vector2d& centre, int width, int height) const {
  return patchAround(centre, width, height).tileAround(centre, width, height);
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
