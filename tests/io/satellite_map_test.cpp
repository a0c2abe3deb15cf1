#include "pidloc/io/satellite_map.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;

// A map whose pixels encode their own column and row, so every tile can be checked exactly.
cv::Mat codedImage(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      image.at<cv::Vec3b>(r, c) =
          cv::Vec3b(uchar(c % 256), uchar(r % 256), uchar(c / 256 + 16 * (r / 256)));
  return image;
}

const GeodeticPoint kOrigin{49.015003823272, 8.4342971002335, 116.43};
constexpr double kMpp = 0.2;
const Eigen::Vector2d kTopLeft(-100.0, 80.0);  // map frame (east, north) of pixel (0, 0)'s corner

class SatelliteMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_ / "map.tif";
    SatelliteMap::write(path_, codedImage(1000, 800), kOrigin, kMpp, kTopLeft);
  }
  ScratchDir dir_;
  std::filesystem::path path_;
};

TEST_F(SatelliteMapTest, ReopensWithItsGeoreference) {
  const SatelliteMap map = SatelliteMap::open(path_);
  EXPECT_EQ(map.width(), 1000);
  EXPECT_EQ(map.height(), 800);
  EXPECT_DOUBLE_EQ(map.metresPerPixel(), kMpp);
  EXPECT_EQ(map.topLeft(), kTopLeft);
  ASSERT_TRUE(map.origin().has_value());
  EXPECT_NEAR(map.origin()->lat, kOrigin.lat, 1e-11);
  EXPECT_NEAR(map.origin()->lon, kOrigin.lon, 1e-11);
}

TEST_F(SatelliteMapTest, ProjectionPutsTheMapOriginAtTheGeodeticOrigin) {
  GDALDataset* dataset = static_cast<GDALDataset*>(GDALOpen(path_.string().c_str(), GA_ReadOnly));
  ASSERT_NE(dataset, nullptr);
  OGRSpatialReference projected(dataset->GetProjectionRef());
  GDALClose(dataset);
  OGRSpatialReference geographic;
  geographic.SetWellKnownGeogCS("WGS84");
  geographic.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  projected.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformation* to_geo = OGRCreateCoordinateTransformation(&projected, &geographic);
  ASSERT_NE(to_geo, nullptr);
  double x = 0.0, y = 0.0;
  ASSERT_TRUE(to_geo->Transform(1, &x, &y));
  EXPECT_NEAR(x, kOrigin.lon, 1e-9);
  EXPECT_NEAR(y, kOrigin.lat, 1e-9);
  // 100 m east in the raster is 100 m east in the ENU map frame (to a millimetre).
  const LocalEnuFrame enu(GeodeticPoint{kOrigin.lat, kOrigin.lon, 0.0});
  double ex = 100.0, ey = 50.0;
  ASSERT_TRUE(to_geo->Transform(1, &ex, &ey));
  const Eigen::Vector3d e = enu.toEnu({ey, ex, 0.0});
  EXPECT_NEAR(e.x(), 100.0, 1e-3);
  EXPECT_NEAR(e.y(), 50.0, 1e-3);
  OGRCoordinateTransformation::DestroyCT(to_geo);
}

TEST_F(SatelliteMapTest, TileAroundCutsTheRightPixels) {
  const SatelliteMap map = SatelliteMap::open(path_);
  // Centre chosen so the tile's pixel (0, 0) is exactly raster pixel (300, 200).
  const int w = 128, h = 96;
  const Eigen::Vector2d centre(kTopLeft.x() + (300 + 0.5 + w / 2.0) * kMpp,
                               kTopLeft.y() - (200 + 0.5 + h / 2.0) * kMpp);
  const SatelliteTile tile = map.tileAround(centre, w, h);
  ASSERT_EQ(tile.image.size(), cv::Size(w, h));
  const cv::Mat expected = codedImage(1000, 800)(cv::Rect(300, 200, w, h));
  EXPECT_EQ(cv::norm(tile.image, expected, cv::NORM_INF), 0.0);
  // The tile's own geometry agrees: its centre pixel is the requested point.
  EXPECT_LT((tile.mapPointOf(Eigen::Vector2d(w / 2.0, h / 2.0)) - centre).norm(), 1e-9);
  EXPECT_LT((tile.pixelOf(centre) - Eigen::Vector2d(w / 2.0, h / 2.0)).norm(), 1e-9);
}

TEST_F(SatelliteMapTest, HalfPixelShiftInterpolates) {
  const SatelliteMap map = SatelliteMap::open(path_);
  const Eigen::Vector2d centre(kTopLeft.x() + (300 + 1.0 + 16) * kMpp,
                               kTopLeft.y() - (200 + 0.5 + 16) * kMpp);
  const SatelliteTile tile = map.tileAround(centre, 32, 32);
  // Blue encodes the column: between columns 300 and 301 lies 300.5 -> 300 or 301 after rounding.
  const int blue = tile.image.at<cv::Vec3b>(0, 0)[0];
  EXPECT_TRUE(blue == 300 % 256 || blue == 301 % 256);
  EXPECT_EQ(tile.image.at<cv::Vec3b>(0, 0)[1], 200);
}

TEST_F(SatelliteMapTest, TileOutsideTheMapIsAnError) {
  const SatelliteMap map = SatelliteMap::open(path_);
  EXPECT_FALSE(map.covers({-95.0, 0.0}, 512, 512));
  expectDataError(
      [&] {
        map.tileAround({500.0, 500.0}, 64, 64);
      },
      {"map.tif", "centred at (500.00, 500.00)", "inside the map's extent"});
  expectDataError([&] { map.tileAround({0.0, 0.0}, 2000, 64); }, {"map.tif"});
  EXPECT_TRUE(map.covers({0.0, 0.0}, 64, 64));
}

// A patch kept in memory cuts the same bytes as the map for every tile inside it: the trainer
// cuts tiles around many starts from one patch per frame, and they must be the run's tiles.
TEST_F(SatelliteMapTest, APatchCutsTheMapsOwnTilesAndKnowsItsEdges) {
  const SatelliteMap map = SatelliteMap::open(path_);
  const Eigen::Vector2d truth(3.37, -11.81);
  const OrthophotoPatch patch = map.patchAround(truth, 100 + 42, 100 + 42);
  EXPECT_EQ(patch.metres_per_pixel, kMpp);
  for (const Eigen::Vector2d& start : {truth, Eigen::Vector2d(truth + Eigen::Vector2d(4.0, -3.9)),
                                       Eigen::Vector2d(truth + Eigen::Vector2d(-3.93, 0.11))}) {
    ASSERT_TRUE(patch.covers(start, 100, 100));
    const SatelliteTile a = map.tileAround(start, 100, 100), b = patch.tileAround(start, 100, 100);
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(a.centre, b.centre);
  }
  // 21 whole pixels of margin on a side (42 px plus the one bilinear sampling reads): a start
  // 22 px (4.4 m) off is outside.
  EXPECT_TRUE(patch.covers(truth + Eigen::Vector2d(4.2, -4.2), 100, 100));
  EXPECT_FALSE(patch.covers(truth + Eigen::Vector2d(4.4, 0.0), 100, 100));
  EXPECT_THROW(patch.tileAround(truth + Eigen::Vector2d(0.0, -4.4), 100, 100), std::out_of_range);
}

TEST(SatelliteMap, NonRasterFileIsAnError) {
  ScratchDir dir;
  testing::writeText(dir / "map.tif", "not a tiff");
  expectDataError([&] { SatelliteMap::open(dir / "map.tif"); }, {"map.tif", "GeoTIFF"});
  expectDataError([&] { SatelliteMap::open(dir / "none.tif"); }, {"none.tif", "no such file"});
}

}  // namespace
}  // namespace pidloc
