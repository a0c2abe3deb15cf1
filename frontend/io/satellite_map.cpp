#include "frontend/io/satellite_map.h"

#include <fmt/format.h>
#include <gdal_priv.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "frontend/io/atomic_file.h"
#include "frontend/io/data_error.h"
#include "frontend/io/geotiff.h"

namespace pidloc {
using geotiff::lastGdalError;

SatelliteMap::SatelliteMap(SatelliteMap&&) noexcept = default;
SatelliteMap& SatelliteMap::operator=(SatelliteMap&&) noexcept = default;
SatelliteMap::~SatelliteMap() = default;

SatelliteMap SatelliteMap::open(const std::filesystem::path& path) {
  const std::string name = path.string();
  SatelliteMap map;
  map.path_ = path;
  map.dataset_ = geotiff::openReadOnly(path);
  GDALDataset* raw = map.dataset_.get();
  const geotiff::NorthUp georeference = geotiff::northUpGeoreference(raw, name);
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
  map.metres_per_pixel_ = georeference.metres_per_pixel;
  map.top_left_ = georeference.top_left;
  map.origin_ = geotiff::originOf(raw);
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
