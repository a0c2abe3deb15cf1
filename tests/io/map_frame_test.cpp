// Rasters from elsewhere brought into the map frame: pidloc's own orthophoto and DEM,
// reprojected by GDAL's warper into UTM 32N (EPSG:25832) and Web Mercator (EPSG:3857) as a
// user's files would be, then opened with a MapFrameRequest, must give back the native tiles
// and heights; a DEM in a CRS with a vertical datum is converted to ellipsoidal heights; rasters
// that cannot be placed are refused, naming the file.
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "pidloc/io/elevation_map.h"
#include "pidloc/io/map_agreement.h"
#include "pidloc/io/satellite_map.h"
#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;
namespace fs = std::filesystem;

const GeodeticPoint kOrigin{49.015, 8.4343, 116.4};
const Eigen::Vector2d kTopLeft(-60.0, 50.0);
constexpr double kMpp = 0.2;
constexpr int kSide = 600;  // 120 m

// A texture with detail at a few pixels and at tens of metres, as roads and roofs give.
cv::Mat texture() {
  cv::Mat noise(kSide, kSide, CV_8UC3), fine, coarse;
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, fine, cv::Size(0, 0), 1.5);
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 12.0);
  cv::Mat out;
  cv::addWeighted(fine, 1.0, coarse, 3.0, -250.0, out);
  return out;
}

// gdalwarp FILE -t_srs CRS -tr RES RES [-nomd] OUT, through GDAL's library.
void reproject(const fs::path& in, const fs::path& out, const std::string& crs, double resolution,
               bool keep_metadata = false, const std::string& output_type = "") {
  GDALAllRegister();
  GDALDatasetH source = GDALOpen(in.c_str(), GA_ReadOnly);
  ASSERT_NE(source, nullptr);
  const std::string side = std::to_string(resolution);
  std::vector<std::string> args = {"-t_srs", crs, "-tr", side, side, "-r", "bilinear"};
  if (!keep_metadata) args.push_back("-nomd");
  if (!output_type.empty()) args.insert(args.end(), {"-ot", output_type, "-dstnodata", "-9999"});
  char** argv = nullptr;
  for (const std::string& a : args) argv = CSLAddString(argv, a.c_str());
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(argv, nullptr);
  CSLDestroy(argv);
  GDALDatasetH warped = GDALWarp(out.c_str(), nullptr, 1, &source, options, nullptr);
  GDALWarpAppOptionsFree(options);
  ASSERT_NE(warped, nullptr) << CPLGetLastErrorMsg();
  GDALClose(warped);
  GDALClose(source);
}

const std::vector<Eigen::Vector2d> kCentres = {
    {0.0, 0.0}, {-20.0, 25.0}, {25.0, -30.0}, {30.0, 20.0}, {-25.0, -25.0}};

struct Case {
  std::string crs;
  double resolution;  // in the CRS's units; Web Mercator's metres are 1/cos(49°) ground metres
};

TEST(MapFrame, AnOrthophotoInUtmOrWebMercatorGivesBackTheNativeTiles) {
  ScratchDir dir;
  SatelliteMap::write(dir / "native.tif", texture(), kOrigin, kMpp, kTopLeft);
  const SatelliteMap native = SatelliteMap::open(dir / "native.tif");
  for (const Case& c : {Case{"EPSG:25832", 0.2}, Case{"EPSG:3857", 0.3}}) {
    SCOPED_TRACE(c.crs);
    const fs::path foreign = dir / ("foreign_" + c.crs.substr(5) + ".tif");
    reproject(dir / "native.tif", foreign, c.crs, c.resolution);
    // Without a request there is no frame to put it in: its own coordinates are not the map's.
    EXPECT_FALSE(SatelliteMap::open(foreign).origin());

    const SatelliteMap map = SatelliteMap::open(foreign, MapFrameRequest{kOrigin, kMpp});
    ASSERT_TRUE(map.origin());
    EXPECT_NEAR(map.origin()->lat, kOrigin.lat, 1e-12);
    EXPECT_DOUBLE_EQ(map.metresPerPixel(), kMpp);
    EXPECT_NE(map.provenance().find(c.crs), std::string::npos) << map.provenance();
    const std::vector<TileAgreement> tiles = compareMaps(native, map, kCentres, 128);
    ASSERT_EQ(tiles.size(), kCentres.size());
    for (const TileAgreement& d : tiles) {
      // Two bilinear resamplings blur fine detail, but the georeference must agree.
      EXPECT_LT(d.shift_px.norm(), 0.1) << d.centre.transpose();
      EXPECT_LT(d.mean_abs_difference, 2.0) << d.centre.transpose();
    }
  }
}

TEST(MapFrame, APidlocMapReprojectedByGdalwarpIsNotReadAsTheMapFrame) {
  ScratchDir dir;
  SatelliteMap::write(dir / "native.tif", texture(), kOrigin, kMpp, kTopLeft);
  // gdalwarp copies metadata: the origin is still there, the coordinates are UTM's.
  reproject(dir / "native.tif", dir / "utm.tif", "EPSG:25832", 0.2, /*keep_metadata=*/true);
  const SatelliteMap map = SatelliteMap::open(dir / "utm.tif", MapFrameRequest{kOrigin, kMpp});
  EXPECT_NE(map.provenance(), "native");
  const SatelliteMap native = SatelliteMap::open(dir / "native.tif");
  EXPECT_LT(compareMaps(native, map, {{5.0, 5.0}}, 128).at(0).shift_px.norm(), 0.1);
}

TEST(MapFrame, APidlocMapAtAnotherPixelSizeIsResampledInItsOwnFrame) {
  ScratchDir dir;
  SatelliteMap::write(dir / "native.tif", texture(), kOrigin, kMpp, kTopLeft);
  const GeodeticPoint elsewhere{49.02, 8.44, 110.0};
  const SatelliteMap map = SatelliteMap::open(dir / "native.tif", MapFrameRequest{elsewhere, 0.25});
  EXPECT_NEAR(map.origin()->lat, kOrigin.lat, 1e-12);  // its own origin, not the request's
  EXPECT_DOUBLE_EQ(map.metresPerPixel(), 0.25);
  const SatelliteMap same =
      SatelliteMap::open(dir / "native.tif", MapFrameRequest{elsewhere, kMpp});
  EXPECT_EQ(same.provenance(), "native");
}

// Altitudes of a gentle hill on a 1 m grid around the origin.
cv::Mat hillAltitudes(int side) {
  cv::Mat alt(side, side, CV_32F);
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const double e = c + 0.5 - side / 2.0, n = side / 2.0 - r - 0.5;
      alt.at<float>(r, c) = float(120.0 + 0.03 * e + 4.0 * std::exp(-(e * e + n * n) / 2000.0));
    }
  }
  return alt;
}

TEST(MapFrame, ADemInUtmGivesBackTheNativeHeights) {
  ScratchDir dir;
  constexpr int kDemSide = 160;
  const Eigen::Vector2d top_left(-kDemSide / 2.0, kDemSide / 2.0);
  ElevationMap::write(dir / "dem.tif", hillAltitudes(kDemSide), kOrigin, 1.0, top_left);
  reproject(dir / "dem.tif", dir / "dem_utm.tif", "EPSG:25832", 1.0, false, "Float32");
  const ElevationMap native = ElevationMap::open(dir / "dem.tif");
  const ElevationMap dem =
      ElevationMap::open(dir / "dem_utm.tif", MapFrameRequest{kOrigin, 0.0}, 0.0);
  EXPECT_NE(dem.provenance().find("EPSG:25832"), std::string::npos) << dem.provenance();
  EXPECT_NE(dem.heightReference().find("no vertical datum"), std::string::npos)
      << dem.heightReference();
  for (const Eigen::Vector2d& p : kCentres) {
    const auto a = native.heightAt(p), b = dem.heightAt(p);
    ASSERT_TRUE(a && b) << p.transpose();
    EXPECT_NEAR(*a, *b, 0.02) << p.transpose();
  }
  // A stated offset is applied where no datum is converted.
  const ElevationMap shifted =
      ElevationMap::open(dir / "dem_utm.tif", MapFrameRequest{kOrigin, 0.0}, 1.5);
  EXPECT_NEAR(*shifted.heightAt({0, 0}), *dem.heightAt({0, 0}) + 1.5, 1e-4);
  EXPECT_NE(shifted.heightReference().find("+1.50 m"), std::string::npos);
}

TEST(MapFrame, ADemOverTheEgm96GeoidBecomesEllipsoidalHeights) {
  if (!fs::exists("/usr/share/proj/egm96_15.gtx") &&
      !fs::exists("/usr/share/proj/us_nga_egm96_15.tif")) {
    GTEST_SKIP() << "PROJ's EGM96 grid is not installed (Debian: proj-data)";
  }
  ScratchDir dir;
  ElevationMap::write(dir / "dem.tif", cv::Mat(100, 100, CV_32F, cv::Scalar(100.0f)), kOrigin, 1.0,
                      {-50.0, 50.0});
  reproject(dir / "dem.tif", dir / "dem_utm.tif", "EPSG:25832", 1.0, false, "Float32");
  {  // Declare the heights orthometric, over EGM96: ETRS89 / UTM 32N + EGM96 height.
    GDALDataset* raw =
        static_cast<GDALDataset*>(GDALOpen((dir / "dem_utm.tif").c_str(), GA_Update));
    ASSERT_NE(raw, nullptr);
    OGRSpatialReference compound;
    ASSERT_EQ(compound.SetFromUserInput("EPSG:25832+5773"), OGRERR_NONE);
    raw->SetSpatialRef(&compound);
    GDALClose(raw);
  }
  const ElevationMap dem =
      ElevationMap::open(dir / "dem_utm.tif", MapFrameRequest{kOrigin, 0.0}, 9.0);
  EXPECT_NE(dem.heightReference().find("converted"), std::string::npos) << dem.heightReference();
  // EGM96's geoid lies about 47.5 m above the WGS84 ellipsoid around Karlsruhe; the offset,
  // for heights PROJ does not convert, is not applied.
  const double ellipsoidal = ElevationMap::altitude(*dem.heightAt({0, 0}), {0, 0}, kOrigin);
  EXPECT_GT(ellipsoidal - 100.0, 46.0) << dem.heightReference();
  EXPECT_LT(ellipsoidal - 100.0, 49.0);
}

TEST(MapFrame, RastersThatCannotBePlacedAreRefusedNamingTheFile) {
  ScratchDir dir;
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  const auto plain = [&](const fs::path& path, int bands, GDALDataType type) {
    GDALDataset* raw = gtiff->Create(path.c_str(), 32, 32, bands, type, nullptr);
    return raw;
  };
  const MapFrameRequest request{kOrigin, kMpp};
  {  // No geotransform.
    GDALClose(plain(dir / "bare.tif", 3, GDT_Byte));
    expectDataError([&] { SatelliteMap::open(dir / "bare.tif", request); },
                    {"bare.tif", "geotransform"});
  }
  {  // A geotransform but no CRS.
    GDALDataset* raw = plain(dir / "no_crs.tif", 3, GDT_Byte);
    double gt[6] = {500000, 0.2, 0, 5430000, 0, -0.2};
    raw->SetGeoTransform(gt);
    GDALClose(raw);
    expectDataError([&] { SatelliteMap::open(dir / "no_crs.tif", request); },
                    {"no_crs.tif", "CRS", "none"});
  }
  {  // An engineering CRS: PROJ knows no way from it to the Earth.
    GDALDataset* raw = plain(dir / "local.tif", 1, GDT_Float32);
    double gt[6] = {0, 1, 0, 0, 0, -1};
    raw->SetGeoTransform(gt);
    raw->SetProjection(
        "LOCAL_CS[\"site grid\",UNIT[\"metre\",1],AXIS[\"X\",EAST],AXIS[\"Y\",NORTH]]");
    GDALClose(raw);
    expectDataError([&] { ElevationMap::open(dir / "local.tif", request); },
                    {"local.tif", "CRS", "PROJ"});
  }
  {  // 16-bit orthophoto bands.
    GDALClose(plain(dir / "sixteen.tif", 3, GDT_UInt16));
    expectDataError([&] { SatelliteMap::open(dir / "sixteen.tif", request); },
                    {"sixteen.tif", "8-bit"});
  }
}

}  // namespace
}  // namespace pidloc
