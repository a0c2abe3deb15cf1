// Not a fuzz target: writes the small seed files of the geotiff and image targets with pidloc's
// own writers (SatelliteMap::write, ElevationMap::write, writeImage), plus GDAL copies of them in
// the layouts pidloc does not write itself (stripped, uncompressed, grey, integer DEMs) so that
// mutations reach the TIFF tags instead of a DEFLATE stream. Every file is a 16x16 (or smaller)
// raster, a few KiB. Files the simulator wrote (its orthophoto and DEM GeoTIFFs, its camera
// PNGs) may follow: a 16x16 piece of each, with its georeference, joins the seeds.
// Usage: write_fuzz_seeds GEOTIFF_DIR IMAGE_DIR [SIMULATED.tif|SIMULATED.png ...]
#include <gdal_priv.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "pidloc/io/data_error.h"
#include "pidloc/io/elevation_map.h"
#include "pidloc/io/geotiff.h"
#include "pidloc/io/image.h"
#include "pidloc/io/satellite_map.h"

namespace fs = std::filesystem;
using pidloc::ElevationMap;
using pidloc::GeodeticPoint;
using pidloc::SatelliteMap;

namespace {
const GeodeticPoint kOrigin{49.011213, 8.422885, 112.99};  // the first OXTS packet of drive 0001
const Eigen::Vector2d kTopLeft(-1.6, 1.6);
constexpr double kMpp = 0.2;

cv::Mat colourRamp(int rows, int cols) {
  cv::Mat image(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(16 * c, 16 * r, 8 * (r + c));
  return image;
}

// A GDAL copy of `from` in another GeoTIFF layout; `type` != GDT_Unknown converts the samples.
void copyAs(const fs::path& from, const fs::path& to, std::initializer_list<const char*> options,
            GDALDataType type = GDT_Unknown, int bands = 0) {
  GDALDataset* source = static_cast<GDALDataset*>(GDALOpen(from.c_str(), GA_ReadOnly));
  if (!source) throw std::runtime_error("cannot reopen " + from.string());
  GDALDataset* copy_from = source;
  GDALDataset* mem = nullptr;
  if (type != GDT_Unknown || bands != 0) {  // through a MEM dataset, converted
    const int n = bands ? bands : source->GetRasterCount();
    const GDALDataType t =
        type != GDT_Unknown ? type : source->GetRasterBand(1)->GetRasterDataType();
    mem = GetGDALDriverManager()->GetDriverByName("MEM")->Create(
        "", source->GetRasterXSize(), source->GetRasterYSize(), n, t, nullptr);
    double gt[6];
    source->GetGeoTransform(gt);
    mem->SetGeoTransform(gt);
    mem->SetProjection(source->GetProjectionRef());
    mem->SetMetadata(source->GetMetadata());
    const int w = source->GetRasterXSize(), h = source->GetRasterYSize();
    std::vector<double> buffer(std::size_t(w) * h);
    for (int b = 1; b <= n; ++b) {
      GDALRasterBand* in = source->GetRasterBand(b);
      GDALRasterBand* to_band = mem->GetRasterBand(b);
      int has_nodata = 0;
      const double nodata = in->GetNoDataValue(&has_nodata);
      if (has_nodata) to_band->SetNoDataValue(nodata);
      if (in->RasterIO(GF_Read, 0, 0, w, h, buffer.data(), w, h, GDT_Float64, 0, 0) != CE_None ||
          to_band->RasterIO(GF_Write, 0, 0, w, h, buffer.data(), w, h, GDT_Float64, 0, 0) !=
              CE_None)
        throw std::runtime_error("cannot convert " + from.string());
    }
    copy_from = mem;
  }
  char** list = nullptr;
  for (const char* o : options) list = CSLAddString(list, o);
  GDALDataset* out = GetGDALDriverManager()->GetDriverByName("GTiff")->CreateCopy(
      to.c_str(), copy_from, FALSE, list, nullptr, nullptr);
  CSLDestroy(list);
  if (!out) throw std::runtime_error("cannot write " + to.string());
  GDALClose(out);
  if (mem) GDALClose(mem);
  GDALClose(source);
}

void writeGeoTiffs(const fs::path& dir) {
  fs::create_directories(dir);
  // What pidloc writes: tiled, DEFLATE, origin metadata and the local orthographic projection.
  SatelliteMap::write(dir / "satellite_16.tif", colourRamp(16, 16), kOrigin, kMpp, kTopLeft);
  cv::Mat altitudes(16, 16, CV_32F);
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < 16; ++c)
      altitudes.at<float>(r, c) = float(kOrigin.alt + 0.1 * c - 0.05 * r);
  altitudes.at<float>(3, 4) = std::numeric_limits<float>::quiet_NaN();  // a hole: no-data
  ElevationMap::write(dir / "dem_16.tif", altitudes, kOrigin, 1.0, {-8.0, 8.0});

  const std::initializer_list<const char*> stripped = {"TILED=NO", "COMPRESS=NONE", "BLOCKYSIZE=4"};
  copyAs(dir / "satellite_16.tif", dir / "satellite_16_stripped.tif", stripped);
  copyAs(dir / "satellite_16.tif", dir / "satellite_16_tiled16.tif",
         {"TILED=YES", "BLOCKXSIZE=16", "BLOCKYSIZE=16", "COMPRESS=NONE"});
  copyAs(dir / "satellite_16.tif", dir / "satellite_16_grey.tif", stripped, GDT_Byte, 1);
  copyAs(dir / "dem_16.tif", dir / "dem_16_stripped.tif", stripped);
  copyAs(dir / "dem_16.tif", dir / "dem_16_int16.tif", stripped, GDT_Int16);
  copyAs(dir / "dem_16.tif", dir / "dem_16_float64.tif", stripped, GDT_Float64);
  // A map from elsewhere: no pidloc origin metadata (SatelliteMap opens it, ElevationMap not).
  {
    GDALDataset* mem =
        GetGDALDriverManager()->GetDriverByName("MEM")->Create("", 8, 8, 3, GDT_Byte, nullptr);
    double gt[6] = {455000.0, 0.5, 0.0, 5430000.0, 0.0, -0.5};
    mem->SetGeoTransform(gt);
    GDALDataset* out = GetGDALDriverManager()->GetDriverByName("GTiff")->CreateCopy(
        (dir / "foreign_8.tif").c_str(), mem, FALSE, nullptr, nullptr, nullptr);
    GDALClose(out);
    GDALClose(mem);
  }
}

void writeImages(const fs::path& dir) {
  fs::create_directories(dir);
  const cv::Mat bgr = colourRamp(16, 16);
  pidloc::writeImage(dir / "bgr_16.png", bgr);
  cv::Mat grey, bgra, deep;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgr.convertTo(deep, CV_16UC3, 257.0);
  pidloc::writeImage(dir / "grey_16.png", grey);
  pidloc::writeImage(dir / "bgra_16.png", bgra);
  pidloc::writeImage(dir / "bgr16bit_16.png", deep);
  pidloc::writeImage(dir / "bgr_5x3.png", colourRamp(3, 5));
  pidloc::writeImage(dir / "bgr_16.jpg", bgr);
}
// A 16x16 piece from the middle of a simulated orthophoto or DEM, georeferenced as it was.
void writeSimulatedPiece(const fs::path& from, const fs::path& dir) {
  const fs::path to = dir / ("sim_" + from.stem().string() + "_16.tif");
  try {
    const SatelliteMap map = SatelliteMap::open(from);
    if (!map.origin()) return;
    const Eigen::Vector2d centre =
        map.topLeft() +
        map.metresPerPixel() * Eigen::Vector2d(map.width() / 2.0, -map.height() / 2.0);
    const pidloc::OrthophotoPatch piece = map.patchAround(centre, 15, 15);  // 16x16 px
    SatelliteMap::write(to, piece.image, *map.origin(), map.metresPerPixel(), piece.top_left);
    return;
  } catch (const pidloc::DataError&) {  // not an orthophoto: a DEM?
  }
  const ElevationMap dem = ElevationMap::open(from);
  const double mpp = dem.metresPerPixel();
  // The DEM's own pixels, 16x16 of them from where its first heights are.
  const Eigen::Vector2d top_left = dem.topLeft() + mpp * Eigen::Vector2d(8.0, -8.0);
  cv::Mat altitudes(16, 16, CV_32F);
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      const Eigen::Vector2d p = top_left + mpp * Eigen::Vector2d(c + 0.5, -(r + 0.5));
      const std::optional<double> z = dem.heightAt(p);
      altitudes.at<float>(r, c) = z ? float(ElevationMap::altitude(*z, p, dem.origin()))
                                    : std::numeric_limits<float>::quiet_NaN();
    }
  }
  ElevationMap::write(to, altitudes, dem.origin(), mpp, top_left);
}

// A 16x16 piece from the middle of a simulated camera image.
void writeSimulatedImage(const fs::path& from, const fs::path& dir) {
  const cv::Mat image = pidloc::readImage(from);
  if (image.cols < 16 || image.rows < 16) return;
  const cv::Rect middle(image.cols / 2 - 8, image.rows / 2 - 8, 16, 16);
  pidloc::writeImage(dir / ("sim_" + from.stem().string() + "_16.png"), image(middle).clone());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s GEOTIFF_DIR IMAGE_DIR [SIMULATED.tif|SIMULATED.png ...]\n",
                 argv[0]);
    return 2;
  }
  pidloc::geotiff::registerGdal();
  writeGeoTiffs(argv[1]);
  writeImages(argv[2]);
  for (int i = 3; i < argc; ++i) {
    const fs::path file = argv[i];
    try {
      if (file.extension() == ".tif") writeSimulatedPiece(file, argv[1]);
      if (file.extension() == ".png") writeSimulatedImage(file, argv[2]);
    } catch (const pidloc::DataError& e) {  // a simulated file is a bonus, not a requirement
      std::fprintf(stderr, "write_fuzz_seeds: skipping %s: %s\n", file.c_str(), e.what());
    }
  }
  return 0;
}
