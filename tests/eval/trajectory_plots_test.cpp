#include "pidloc/eval/trajectory_plots.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pidloc/eval/plot_canvas.h"
#include "synthetic_trajectories.h"
#include "tests/support/scratch_dir.h"

namespace pidloc::eval {
namespace {
namespace fs = std::filesystem;
using pidloc::testing::ScratchDir;

TEST(PlotCanvas, NiceTicksUseOneTwoFiveSteps) {
  const std::vector<double> ticks = niceTicks(-3.0, 47.0, 6);
  ASSERT_GE(ticks.size(), 2u);
  EXPECT_DOUBLE_EQ(ticks[1] - ticks[0], 10.0);
  EXPECT_DOUBLE_EQ(ticks.front(), 0.0);
  EXPECT_DOUBLE_EQ(ticks.back(), 40.0);
  EXPECT_DOUBLE_EQ(niceTicks(0.0, 0.9, 5)[1], 0.2);
}

TEST(PlotCanvas, EqualAspectDrawsACircleRound) {
  PlotSpec spec;
  spec.equal_aspect = true;
  spec.width = 900;
  spec.height = 500;
  PlotSeries circle{"", {}, cv::Scalar(0, 0, 255), 1};  // unlabelled: no red legend line
  for (int i = 0; i <= 360; ++i) {
    circle.points.emplace_back(std::cos(i * M_PI / 180), std::sin(i * M_PI / 180));
  }
  spec.series.push_back(circle);
  const cv::Mat image = renderLinePlot(spec);
  // Bounding box of the pure-red pixels: as wide as it is tall.
  cv::Mat red;
  cv::inRange(image, cv::Scalar(0, 0, 200), cv::Scalar(80, 80, 255), red);
  const cv::Rect box = cv::boundingRect(red);
  EXPECT_NEAR(static_cast<double>(box.width) / box.height, 1.0, 0.05);
  EXPECT_THROW(renderLinePlot(PlotSpec{}), std::invalid_argument);
}

TEST(TrajectoryPlots, WidestPlaneIsXzForKittiCameraFramesAndXyForMaps) {
  std::vector<Eigen::Vector3d> kitti = {{0, 0, 0}, {5, 0.5, 50}, {30, 1.0, 80}};
  EXPECT_EQ(widestPlane({kitti}).horizontal_axis, 0);
  EXPECT_EQ(widestPlane({kitti}).vertical_axis, 2);
  std::vector<Eigen::Vector3d> enu = {{0, 0, 0}, {40, 10, 1}, {60, 70, 2}};
  EXPECT_EQ(widestPlane({enu}).vertical_axis, 1);
  EXPECT_EQ(widestPlane({}).vertical_axis, 1);
}

TEST(TrajectoryPlots, WritesReadablePngs) {
  const ScratchDir dir;
  const fs::path folder = dir / "plots";  // not there yet: the writers make it
  std::vector<Eigen::Vector3d> gt, est;
  std::vector<double> distances, errors;
  for (const Pose3& p : testing::helix(100)) {
    gt.emplace_back(p.translation());
    est.emplace_back(p.translation() + Eigen::Vector3d(0.3, -0.2, 0.0));
    distances.push_back(static_cast<double>(distances.size()));
    errors.push_back(0.36);
  }
  writeBirdsEyePlot(folder / "trajectory.png", gt, {{"est", est}}, "helix");
  writeErrorOverDistancePlot(folder / "ape.png", {{"est", distances, errors}}, "helix");
  const cv::Mat birds_eye = cv::imread((folder / "trajectory.png").string());
  const cv::Mat ape = cv::imread((folder / "ape.png").string());
  EXPECT_EQ(birds_eye.cols, 1000);
  EXPECT_EQ(ape.rows, 600);
  // Nothing but the two files: the temporary names were renamed away.
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator{}), 2);
  EXPECT_THROW(writeErrorOverDistancePlot(folder / "bad.png", {{"est", {1.0}, {}}}, ""),
               std::invalid_argument);
}

}  // namespace
}  // namespace pidloc::eval
