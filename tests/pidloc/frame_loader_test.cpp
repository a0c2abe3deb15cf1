// Frames from the cross-view layout, and bad input: wrong image size, too few LiDAR points,
// no point in the camera's view.
#include "frontend/pidloc/frame_loader.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "frontend/io/cross_view.h"
#include "frontend/io/data_error.h"
#include "frontend/io/image.h"
#include "frontend/io/kitti_calibration.h"
#include "frontend/io/oxts.h"
#include "frontend/io/point_cloud.h"
#include "tests/pidloc/mini_layout.h"
#include "tests/pidloc/tiny.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::MiniLayout;
using testing::tinyConfig;

TEST(PidlocFrames, LoadsAFrameWithTheSplitPerturbation) {
  PidlocConfig c = tinyConfig();
  c.data.tile_metres_per_pixel = 0.5;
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

}  // namespace
}  // namespace pidloc
