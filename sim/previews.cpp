#include "pidloc/sim/previews.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace pidloc::sim {
namespace {
cv::Scalar heightColour(float z) {
  // -2 m (ground below the sensor) blue ... +6 m red, through OpenCV's JET map.
  const int level = std::clamp(int((z + 2.0f) / 8.0f * 255.0f), 0, 255);
  cv::Mat one(1, 1, CV_8U, cv::Scalar(level)), coloured;
  cv::applyColorMap(one, coloured, cv::COLORMAP_JET);
  const cv::Vec3b c = coloured.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

void drawArrow(cv::Mat& image, const cv::Point2d& at, double heading_image, double length,
               const cv::Scalar& colour) {
  const cv::Point2d tip =
      at + length * cv::Point2d(std::cos(heading_image), std::sin(heading_image));
  cv::arrowedLine(image, at, tip, cv::Scalar(0, 0, 0), 5, cv::LINE_AA, 0, 0.35);
  cv::arrowedLine(image, at, tip, colour, 3, cv::LINE_AA, 0, 0.35);
  cv::circle(image, at, 5, colour, cv::FILLED, cv::LINE_AA);
}
}  // namespace

cv::Mat lidarBirdsEye(const PointCloud& cloud, double extent, int pixels) {
  cv::Mat image(pixels, pixels, CV_8UC3, cv::Scalar(20, 20, 20));
  const double scale = pixels / extent;
  // Sensor frame x forward (up in the picture), y left (left in the picture).
  for (const Eigen::Vector3f& p : cloud.points) {
    const int u = int(pixels / 2 - p.y() * scale), v = int(pixels / 2 - p.x() * scale);
    if (u < 0 || v < 0 || u >= pixels || v >= pixels) continue;
    const cv::Scalar c = heightColour(p.z() + 1.73f);
    image.at<cv::Vec3b>(v, u) = cv::Vec3b(uchar(c[0]), uchar(c[1]), uchar(c[2]));
  }
  drawArrow(image, cv::Point2d(pixels / 2.0, pixels / 2.0), -M_PI / 2, 30,
            cv::Scalar(255, 255, 255));
  cv::putText(image, "LiDAR, bird's-eye, 10 m grid", {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              {230, 230, 230}, 1, cv::LINE_AA);
  for (double g = -extent / 2; g <= extent / 2; g += 10) {
    const int px = int(pixels / 2 + g * scale);
    cv::line(image, {px, 0}, {px, pixels - 1}, {60, 60, 60}, 1);
    cv::line(image, {0, px}, {pixels - 1, px}, {60, 60, 60}, 1);
  }
  return image;
}

cv::Mat tileWithPose(const SatelliteTile& tile, const Pose3& map_from_vehicle,
                     const PointCloud& cloud, const Pose3& map_from_velodyne) {
  cv::Mat image = tile.image.clone();
  for (std::size_t i = 0; i < cloud.size(); i += 3) {
    const Eigen::Vector3d x = map_from_velodyne * cloud.points[i].cast<double>();
    const Eigen::Vector2d uv = tile.pixelOf(x.head<2>());
    const int u = int(std::lround(uv.x())), v = int(std::lround(uv.y()));
    if (u < 0 || v < 0 || u >= image.cols || v >= image.rows) continue;
    const cv::Scalar c = heightColour(float(x.z() - map_from_vehicle.translation().z() + 0.9));
    image.at<cv::Vec3b>(v, u) = cv::Vec3b(uchar(c[0]), uchar(c[1]), uchar(c[2]));
  }
  const Eigen::Vector2d at = tile.pixelOf(map_from_vehicle.translation().head<2>());
  const double yaw = yawOf(map_from_vehicle.linear());
  drawArrow(image, {at.x(), at.y()}, -yaw, 40, cv::Scalar(0, 255, 255));  // image v points south
  cv::putText(image, "satellite tile, ground-truth pose, LiDAR", {8, 20}, cv::FONT_HERSHEY_SIMPLEX,
              0.5, {255, 255, 255}, 1, cv::LINE_AA);
  return image;
}

cv::Mat mapWithPath(const cv::Mat& ortho, const Eigen::Vector2d& top_left, double mpp,
                    const std::vector<Pose3>& path, int max_side) {
  const double scale = std::min(1.0, double(max_side) / std::max(ortho.cols, ortho.rows));
  cv::Mat image;
  cv::resize(ortho, image, cv::Size(), scale, scale, cv::INTER_AREA);
  std::vector<cv::Point> points;
  for (const Pose3& pose : path) {
    const Eigen::Vector3d t = pose.translation();
    points.emplace_back(int((t.x() - top_left.x()) / mpp * scale),
                        int((top_left.y() - t.y()) / mpp * scale));
  }
  cv::polylines(image, points, false, cv::Scalar(0, 0, 0), 5, cv::LINE_AA);
  cv::polylines(image, points, false, cv::Scalar(0, 220, 255), 2, cv::LINE_AA);
  if (!path.empty()) {
    drawArrow(image, points.front(), -yawOf(path.front().linear()), 25, cv::Scalar(0, 255, 0));
  }
  return image;
}

}  // namespace pidloc::sim
