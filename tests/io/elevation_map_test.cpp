// ElevationMap: a DEM GeoTIFF written and read back through GDAL; heights and slopes of a known
// plane, the altitude <-> map-frame conversion, holes, and bad files.
#include "pidloc/io/elevation_map.h"

#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pidloc/io/satellite_map.h"
#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;

const GeodeticPoint kOrigin{49.015, 8.4343, 116.4};
const Eigen::Vector2d kTopLeft(-50.0, 40.0);
constexpr double kMpp = 1.0;

// Altitudes of the plane z = 2 + 0.04 e - 0.01 n (map frame) on a 100 x 80 m grid.
cv::Mat planeAltitudes() {
  cv::Mat alt(80, 100, CV_32F);
  for (int r = 0; r < alt.rows; ++r) {
    for (int c = 0; c < alt.cols; ++c) {
      const Eigen::Vector2d p = kTopLeft + kMpp * Eigen::Vector2d(c + 0.5, -(r + 0.5));
      alt.at<float>(r, c) =
          float(ElevationMap::altitude(2.0 + 0.04 * p.x() - 0.01 * p.y(), p, kOrigin));
    }
  }
  return alt;
}

TEST(ElevationMap, ReadsBackHeightsAndSlopesOfAPlane) {
  ScratchDir dir;
  ElevationMap::write(dir / "dem.tif", planeAltitudes(), kOrigin, kMpp, kTopLeft);
  const ElevationMap dem = ElevationMap::open(dir / "dem.tif");
  EXPECT_EQ(dem.metresPerPixel(), kMpp);
  EXPECT_NEAR(dem.origin().lat, kOrigin.lat, 1e-12);
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(12.3, -7.7), Eigen::Vector2d(-40.2, 30.9)}) {
    Eigen::Vector2d gradient;
    const auto z = dem.heightAt(p, &gradient);
    ASSERT_TRUE(z) << p.transpose();
    // float32 altitudes near 116 m hold about 1e-5 m.
    EXPECT_NEAR(*z, 2.0 + 0.04 * p.x() - 0.01 * p.y(), 2e-4) << p.transpose();
    EXPECT_NEAR(gradient.x(), 0.04, 1e-3);
    EXPECT_NEAR(gradient.y(), -0.01, 1e-3);
  }
  EXPECT_FALSE(dem.heightAt({60.0, 0.0}));   // east of the raster
  EXPECT_FALSE(dem.heightAt({0.0, -45.0}));  // south of it
}

TEST(ElevationMap, TheEarthCurvesAwayFromTheMapPlane) {
  // A point 3 km from the origin at the origin's altitude lies 0.71 m below the map's plane.
  EXPECT_NEAR(ElevationMap::mapHeight(kOrigin.alt, {3000.0, 0.0}, kOrigin), -0.706, 0.001);
  EXPECT_NEAR(ElevationMap::altitude(ElevationMap::mapHeight(150.0, {10.0, 20.0}, kOrigin),
                                     {10.0, 20.0}, kOrigin),
              150.0, 1e-9);
}

TEST(ElevationMap, HolesGiveNoHeight) {
  ScratchDir dir;
  cv::Mat alt = planeAltitudes();
  alt.at<float>(40, 50) = std::numeric_limits<float>::quiet_NaN();  // written as no-data
  ElevationMap::write(dir / "dem.tif", alt, kOrigin, kMpp, kTopLeft);
  const ElevationMap dem = ElevationMap::open(dir / "dem.tif");
  const Eigen::Vector2d hole = kTopLeft + Eigen::Vector2d(50.5, -40.5);
  EXPECT_FALSE(dem.heightAt(hole));
  EXPECT_FALSE(dem.heightAt(hole + Eigen::Vector2d(0.7, 0.3)));  // its neighbours interpolate it
  EXPECT_TRUE(dem.heightAt(hole + Eigen::Vector2d(3.0, 0.0)));
}

TEST(ElevationMap, BadFilesAreErrorsNamingThem) {
  ScratchDir dir;
  expectDataError([&] { ElevationMap::open(dir / "none.tif"); }, {"none.tif", "no such file"});
  testing::writeText(dir / "text.tif", "not a tiff");
  expectDataError([&] { ElevationMap::open(dir / "text.tif"); }, {"text.tif", "GeoTIFF"});
  // An orthophoto is not a terrain model: three bands.
  SatelliteMap::write(dir / "rgb.tif", cv::Mat(20, 20, CV_8UC3, cv::Scalar(1, 2, 3)), kOrigin, kMpp,
                      kTopLeft);
  expectDataError([&] { ElevationMap::open(dir / "rgb.tif"); }, {"rgb.tif", "1 band"});
  // A DEM without pidloc's origin metadata cannot be turned into map-frame heights.
  {
    GDALAllRegister();
    GDALDataset* raw = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        (dir / "bare.tif").string().c_str(), 10, 10, 1, GDT_Float32, nullptr);
    double gt[6] = {0.0, 1.0, 0.0, 10.0, 0.0, -1.0};
    raw->SetGeoTransform(gt);
    GDALClose(raw);
  }
  expectDataError([&] { ElevationMap::open(dir / "bare.tif"); }, {"bare.tif", "PIDLOC_ORIGIN"});
  EXPECT_THROW(
      ElevationMap::write(dir / "bad.tif", cv::Mat(3, 3, CV_8UC1), kOrigin, kMpp, kTopLeft),
      DataError);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.tif"));
}

// What the geotiff fuzz target found: georeferences that later become undefined pixel indices or
// tiles found inside and read outside, and a few hundred bytes claiming a raster of 6.4 GB.
TEST(ElevationMap, ImpossibleGeoreferencesAndSizesAreRefusedOnOpening) {
  ScratchDir dir;
  GDALAllRegister();
  const auto dem = [&](const char* name, int width, int height, const double gt[6]) {
    char** options = CSLSetNameValue(nullptr, "SPARSE_OK", "TRUE");
    options = CSLSetNameValue(options, "TILED", "YES");
    GDALDataset* raw = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        (dir / name).string().c_str(), width, height, 1, GDT_Float32, options);
    CSLDestroy(options);
    double copy[6];
    std::copy(gt, gt + 6, copy);
    raw->SetGeoTransform(copy);
    raw->SetMetadataItem("PIDLOC_ORIGIN_LAT", "49.015");
    raw->SetMetadataItem("PIDLOC_ORIGIN_LON", "8.4343");
    GDALClose(raw);
    return dir / name;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double not_finite[6] = {nan, 1.0, 0.0, 10.0, 0.0, -1.0};
  expectDataError([&] { ElevationMap::open(dem("nan.tif", 10, 10, not_finite)); },
                  {"nan.tif", "geotransform", "finite"});
  const double far[6] = {1e12, 1.0, 0.0, 10.0, 0.0, -1.0};
  expectDataError([&] { ElevationMap::open(dem("far.tif", 10, 10, far)); },
                  {"far.tif", "geotransform", "pixels of the map frame's origin"});
  // (SatelliteMap::open reads the geotransform through the same check.)
  const double fine[6] = {0.0, 1.0, 0.0, 10.0, 0.0, -1.0};
  const std::filesystem::path huge = dem("huge.tif", 40000, 40000, fine);
  EXPECT_LT(std::filesystem::file_size(huge), 1u << 20);  // sparse: nothing written
  expectDataError([&] { ElevationMap::open(huge); }, {"huge.tif", "size", "40000 x 40000"});
}

}  // namespace
}  // namespace pidloc
