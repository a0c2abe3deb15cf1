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

// Pixels of exactly `color` in the image's quadrant (left or right half, top or bottom half).
int colouredPixels(const cv::Mat& image, const cv::Scalar& color, bool left, bool top) {
  const cv::Rect quadrant(left ? 0 : image.cols / 2, top ? 0 : image.rows / 2, image.cols / 2,
                          image.rows / 2);
  cv::Mat mask;
  cv::inRange(image(quadrant), color, color, mask);
  return cv::countNonZero(mask);
}

// What is drawn, not only the size: a rising error curve and a falling one, otherwise the same
// (the same label, so the legend is the same in both), differ where the curves are. The rising
// one is low on the left and high on the right, in its series colour.
TEST(TrajectoryPlots, AnErrorCurveIsDrawnWhereItsValuesAre) {
  const ScratchDir dir;
  std::vector<double> distances, rising, falling;
  for (int k = 0; k <= 100; ++k) {
    distances.push_back(k);
    rising.push_back(0.03 * k);
    falling.push_back(3.0 - 0.03 * k);
  }
  writeErrorOverDistancePlot(dir / "rising.png", {{"error", distances, rising}}, "rising");
  writeErrorOverDistancePlot(dir / "falling.png", {{"error", distances, falling}}, "falling");
  const cv::Mat up = cv::imread((dir / "rising.png").string());
  const cv::Mat down = cv::imread((dir / "falling.png").string());
  ASSERT_FALSE(up.empty());
  ASSERT_FALSE(down.empty());
  const cv::Scalar color = seriesColor(0);
  // Top right: the rising curve ends there, the falling one does not pass.
  EXPECT_GT(colouredPixels(up, color, false, true), colouredPixels(down, color, false, true) + 50);
  // Top left: the other way round.
  EXPECT_GT(colouredPixels(down, color, true, true), colouredPixels(up, color, true, true) + 50);
  // Bottom left: the rising curve starts there.
  EXPECT_GT(colouredPixels(up, color, true, false), colouredPixels(down, color, true, false) + 50);
}

}  // namespace
}  // namespace pidloc::eval
