// Frames from the cross-view layout, and bad input: wrong image size, too few LiDAR points,
// no point in the camera's view.
#include "pidloc/frontend/training/frame_loader.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "pidloc/io/cross_view.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/image.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/point_cloud.h"
#include "pidloc/io/satellite_map.h"
#include "tests/pidloc/mini_layout.h"
#include "tests/pidloc/tiny.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::MiniLayout;
using testing::tinyConfig;

TEST(PidlocFrames, LoadsAFrameWithTheSplitPerturbation) {
  PidlocConfig c = tinyConfig();
  c.data.tiles = "ground-truth";
  MiniLayout layout("ok");
  const CrossViewFrames frames(layout.root, "test2", c.data);
  ASSERT_EQ(frames.size(), 1u);
  const PidlocFrame f = frames.load(0);
  EXPECT_EQ(f.points_camera.size(), 16u);
  EXPECT_EQ(f.ground.cols, 32);
  EXPECT_EQ(f.ground.rows, 16);
  EXPECT_EQ(f.satellite.cols, 32);
  EXPECT_EQ(f.tile_size, 64);
  EXPECT_NEAR(f.ground_truth.yaw, 0.7, 1e-9);
  EXPECT_NEAR(f.initial.x, 0.5 * 20.0, 1e-9);
  EXPECT_NEAR(f.initial.y, -0.25 * 20.0, 1e-9);
  EXPECT_NEAR(f.initial.yaw, 0.7 + 0.1 * 10.0 * M_PI / 180.0, 1e-9);
  // Camera and vehicle (here velodyne = IMU) coordinates describe the same points.
  for (std::size_t i = 0; i < f.points_camera.size(); ++i) {
    EXPECT_NEAR(f.points_vehicle[i].x(), f.points_camera[i].z(), 1e-4);
    EXPECT_NEAR(f.points_vehicle[i].y(), -f.points_camera[i].x(), 1e-4);
  }
}

// The honest protocol: the tile is cut from the drive's GeoTIFF around the perturbed start, so
// the start is the tile's centre and the truth lies where the perturbation put it. This fails if
// the default protocol ever centres an eval tile on the true pose again.
TEST(PidlocFrames, DefaultTilesAreCutAroundTheStartNotTheTruth) {
  const PidlocConfig c = tinyConfig();
  ASSERT_EQ(c.data.tiles, "around-start");
  MiniLayout layout("honest");
  const CrossViewFrames frames(layout.root, "test2", c.data);
  const PidlocFrame f = frames.load(0);
  const Pose2 offset = splitOffset(frames.entry(0), c.data);
  ASSERT_GT(std::hypot(offset.x, offset.y), 5.0);
  EXPECT_NEAR(f.initial.x, 0.0, 1e-9);
  EXPECT_NEAR(f.initial.y, 0.0, 1e-9);
  EXPECT_NEAR(f.initial.yaw, 0.7 + offset.yaw, 1e-9);
  EXPECT_NEAR(f.ground_truth.x, -offset.x, 1e-9);
  EXPECT_NEAR(f.ground_truth.y, -offset.y, 1e-9);
  EXPECT_NEAR(f.ground_truth.yaw, 0.7, 1e-9);

  // The tile is the map's tile around the start (the truth is at the map origin), not the one
  // around the truth, and not the layout's satmap/ PNG.
  const SatelliteMap map = SatelliteMap::open(layout.mapPath());
  const auto input = [&](const cv::Mat& bgr) {
    return normaliseImage(bgr, cv::Size(c.data.satellite_size, c.data.satellite_size));
  };
  const auto maxDifference = [](const cv::Mat& a, const cv::Mat& b) {
    return cv::norm(a, b, cv::NORM_INF);
  };
  const cv::Mat around_start =
      input(map.tileAround({offset.x, offset.y}, c.data.tile_size, c.data.tile_size).image);
  const cv::Mat around_truth =
      input(map.tileAround({0, 0}, c.data.tile_size, c.data.tile_size).image);
  EXPECT_EQ(maxDifference(f.satellite, around_start), 0.0);
  EXPECT_GT(maxDifference(f.satellite, around_truth), 0.5);
  PidlocDataConfig truth_centred = c.data;
  truth_centred.tiles = "ground-truth";
  const PidlocFrame g = CrossViewFrames(layout.root, "test2", truth_centred).load(0);
  EXPECT_GT(maxDifference(f.satellite, g.satellite), 0.5);
  EXPECT_EQ(maxDifference(f.ground, g.ground), 0.0);  // the same frame otherwise
}

// What the trainer caches (a source with a margin) gives the frame that loading it gives, for
// any start inside the margin.
TEST(PidlocFrames, ASourcePlacedAtAnOffsetIsTheFrameLoadedAtIt) {
  const PidlocConfig c = tinyConfig();
  MiniLayout layout("source");
  const CrossViewFrames frames(layout.root, "train", c.data);
  const FrameSource source = frames.source(1, 12.0);
  for (const Pose2& offset : {Pose2{11.9, -12.0, 0.1}, Pose2{-3.3, 7.25, -0.2}, Pose2{}}) {
    const PidlocFrame placed = frames.place(source, offset), loaded = frames.load(1, offset);
    EXPECT_EQ(cv::norm(placed.satellite, loaded.satellite, cv::NORM_INF), 0.0);
    EXPECT_NEAR(placed.ground_truth.x, loaded.ground_truth.x, 1e-12);
    EXPECT_NEAR(placed.initial.yaw, loaded.initial.yaw, 1e-12);
  }
  // Beyond the margin the start's tile is not in the cached piece: an error naming the map.
  try {
    frames.place(source, Pose2{30.0, 0.0, 0.0});
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(e.file().find("satellite"), std::string::npos) << e.what();
  }
}

// A start near the map's edge needs only its own tile inside the map (the layout's map reaches
// 50 m from the frame, a tile 16 m and a pixel from its centre); one whose tile leaves the map is
// known before loading (a cascade stops there).
TEST(PidlocFrames, AStartNearTheMapsEdgeLoadsAndOneOffItIsKnownBeforeLoading) {
  const PidlocConfig c = tinyConfig();
  MiniLayout layout("edge");
  const CrossViewFrames frames(layout.root, "train", c.data);
  const Pose2 near_edge{33.4, -33.4, 0.0};
  EXPECT_TRUE(frames.mapCovers(0, near_edge));
  const PidlocFrame f = frames.load(0, near_edge);
  EXPECT_NEAR(f.ground_truth.x, -33.4, 1e-9);
  const Pose2 off_map{40.0, 0.0, 0.0};
  EXPECT_FALSE(frames.mapCovers(0, off_map));
  EXPECT_THROW(frames.load(0, off_map), DataError);
  PidlocDataConfig truth_centred = c.data;
  truth_centred.tiles = "ground-truth";
  EXPECT_TRUE(CrossViewFrames(layout.root, "train", truth_centred).mapCovers(0, off_map));
}

TEST(PidlocFrames, AroundStartWithoutTheDrivesGeoTiffNamesItAndTheWayOut) {
  MiniLayout layout("no_map");
  std::filesystem::remove(layout.mapPath());
  const CrossViewFrames frames(layout.root, "test2", tinyConfig().data);
  try {
    frames.load(0);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(e.file().find(".tif"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ground-truth"), std::string::npos) << e.what();
  }
}

TEST(PidlocFrames, GroundImageOfTheWrongSizeIsADataError) {
  MiniLayout layout("size", cv::Size(60, 32));
  const CrossViewFrames frames(layout.root, "test2", tinyConfig().data);
  try {
    frames.load(0);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(e.file().find("image_02"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("64x32"), std::string::npos) << e.what();
  }
}

TEST(PidlocFrames, FewerPointsThanConfiguredAreResampledBelowMinimumAnError) {
  const PidlocConfig c = tinyConfig();  // num_points 16, min_points 4
  const auto view = testing::viewPoints(10, 4);
  const PidlocFrame f =
      makeFrame(c.data, testing::randomImage(64, 32, 1), testing::randomImage(64, 64, 2), view,
                testing::tinyK(), testing::cameraToVehicle(), 0.5, "<scan>", 9);
  ASSERT_EQ(f.points_camera.size(), 16u);
  for (const Eigen::Vector3f& p : f.points_camera) {
    bool found = false;
    for (const Eigen::Vector3f& q : view) found |= (p - q).norm() < 1e-6f;
    EXPECT_TRUE(found) << "resampling only repeats real points";
  }
  const std::vector<Eigen::Vector3f> three(view.begin(), view.begin() + 3);
  try {
    makeFrame(c.data, testing::randomImage(64, 32, 1), testing::randomImage(64, 64, 2), three,
              testing::tinyK(), testing::cameraToVehicle(), 0.5, "<scan>", 9);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("min_points"), std::string::npos) << e.what();
  }
}

TEST(PidlocFrames, NoPointInTheCameraViewIsAClearError) {
  // Behind the camera, and in front but outside the image.
  std::vector<Eigen::Vector3f> velo{{-5, 0, 0}, {-10, 2, 1}, {5, 50, 0}, {5, -50, 0}};
  MiniLayout layout("empty", {64, 32}, velo);
  const CrossViewFrames frames(layout.root, "test2", tinyConfig().data);
  try {
    frames.load(0);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(e.file().find("velodyne_points"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("field of view"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("none of 4 points"), std::string::npos) << e.what();
  }
}

TEST(PidlocFrames, SamplingIsDeterministicPerFrame) {
  const PidlocConfig c = tinyConfig();
  const auto pts = testing::viewPoints(100, 5);
  auto make = [&](std::uint64_t seed) {
    return makeFrame(c.data, testing::randomImage(64, 32, 1), testing::randomImage(64, 64, 2), pts,
                     testing::tinyK(), testing::cameraToVehicle(), 0.5, "<scan>", seed)
        .points_camera;
  };
  EXPECT_EQ(make(1), make(1));
  EXPECT_NE(make(1), make(2));
}

// A scan thins out with range; data.point_sampling "range" draws evenly over depth bins, so the
// few far points (which pin yaw) are kept rather than outvoted by the near ones.
TEST(PidlocFrames, RangeSamplingKeepsFarPointsThatAUniformDrawLoses) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<float> near(3.0f, 10.0f), far(16.0f, 60.0f), s(-0.45f, 0.45f);
  std::vector<Eigen::Vector3f> scan;
  auto add = [&](float z) { scan.emplace_back(s(rng) * z * 2.0f, s(rng) * z, z); };
  for (int i = 0; i < 900; ++i) add(near(rng));
  for (int i = 0; i < 60; ++i) add(far(rng));
  auto farPoints = [&](const std::string& sampling) {
    PidlocConfig c = tinyConfig();
    c.data.num_points = 64;
    c.data.max_depth = 60.0;
    c.data.point_sampling = sampling;
    const PidlocFrame f =
        makeFrame(c.data, testing::randomImage(64, 32, 1), testing::randomImage(64, 64, 2), scan,
                  testing::tinyK(), testing::cameraToVehicle(), 0.5, "<scan>", 3);
    EXPECT_EQ(f.points_camera.size(), 64u);
    int count = 0;
    for (std::size_t i = 0; i < f.points_camera.size(); ++i) {
      count += f.points_camera[i].z() > 15.0f;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_NE(f.points_camera[i], f.points_camera[j]) << "drawn without replacement";
    }
    return count;
  };
  // Uniformly about 64 * 60 / 960 = 4 far points; by range 6 of the 8 bins lie beyond 15 m and
  // the two near bins' surplus cannot be handed to them beyond what they hold.
  EXPECT_LE(farPoints("uniform"), 12);
  EXPECT_GE(farPoints("range"), 40);
}

PidlocFrame colourFrame(const cv::Mat& ground_bgr, const cv::Mat& satellite_bgr) {
  const PidlocConfig c = tinyConfig();
  return makeFrame(c.data, ground_bgr, satellite_bgr, testing::viewPoints(100, 5), testing::tinyK(),
                   testing::cameraToVehicle(), 0.5, "<scan>", 1);
}

double maxDifference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(PidlocColourJitter, ZeroStrengthLeavesTheFrameAndASeedFixesTheDraw) {
  const PidlocFrame plain =
      colourFrame(testing::randomImage(64, 32, 1), testing::randomImage(64, 64, 2));
  PidlocFrame none = plain, a = plain, b = plain, c = plain;
  jitterColours(none, 0.0, 7);
  EXPECT_EQ(maxDifference(none.ground, plain.ground), 0.0);
  EXPECT_EQ(maxDifference(none.satellite, plain.satellite), 0.0);
  jitterColours(a, 1.0, 7);
  jitterColours(b, 1.0, 7);
  jitterColours(c, 1.0, 8);
  EXPECT_EQ(maxDifference(a.ground, b.ground), 0.0);
  EXPECT_EQ(maxDifference(a.satellite, b.satellite), 0.0);
  EXPECT_GT(maxDifference(a.ground, plain.ground), 0.05);
  EXPECT_GT(maxDifference(a.ground, c.ground), 0.05);
  // The cached frame a copy came from keeps its images.
  EXPECT_EQ(
      maxDifference(
          plain.ground,
          colourFrame(testing::randomImage(64, 32, 1), testing::randomImage(64, 64, 2)).ground),
      0.0);
}

TEST(PidlocColourJitter, ThePaletteChangeIsSharedByBothViewsAndStaysInRange) {
  // Both views pure dark red: whatever channel order and gains a draw picks, the two images
  // must still agree on which channel is strongest, and every value must stay a colour in [0, 1].
  const cv::Mat red(64, 64, CV_8UC3, cv::Scalar(0, 0, 150));  // BGR
  const cv::Scalar mean(0.485, 0.456, 0.406), stddev(0.229, 0.224, 0.225);
  auto strongest = [&](const cv::Mat& normalised) {
    const cv::Vec3f v = normalised.at<cv::Vec3f>(3, 3);
    int best = 0;
    for (int k = 0; k < 3; ++k) {
      const double rgb = v[k] * stddev[k] + mean[k];
      EXPECT_GE(rgb, -1e-5);
      EXPECT_LE(rgb, 1.0 + 1e-5);
      if (rgb > v[best] * stddev[best] + mean[best]) best = k;
    }
    return best;
  };
  int permuted = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    PidlocFrame f = colourFrame(red(cv::Rect(0, 0, 64, 32)), red);
    jitterColours(f, 1.0, seed);
    const int ground = strongest(f.ground);
    EXPECT_EQ(ground, strongest(f.satellite)) << "seed " << seed;
    permuted += ground != 0;
  }
  EXPECT_GT(permuted, 5);  // strength 1 permutes the channels of about half the frames
}

}  // namespace
}  // namespace pidloc
