#include "pidloc/frontend/pidloc/frame.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pidloc/io/data_error.h"

namespace pidloc {

// ImageNet statistics: what a pretrained VGG-16 encoder expects, harmless from scratch.
const cv::Scalar kImageNetMean(0.485, 0.456, 0.406);
const cv::Scalar kImageNetStd(0.229, 0.224, 0.225);

cv::Mat normaliseImage(const cv::Mat& bgr, cv::Size size) {
  cv::Mat resized, rgb, f;
  if (bgr.size() == size) {
    resized = bgr;
  } else {
    cv::resize(bgr, resized, size, 0, 0, cv::INTER_AREA);
  }
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::subtract(f, kImageNetMean, f);
  cv::divide(f, kImageNetStd, f);
  return f;
}

std::vector<Eigen::Vector3f> transformPoints(const PointCloud& scan,
                                             const Eigen::Isometry3d& transform) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(scan.size());
  for (const Eigen::Vector3f& p : scan.points)
    points.push_back((transform * p.cast<double>()).cast<float>());
  return points;
}

namespace {
// A scan's returns thin out with range: in a simulated KITTI frame about 70 % of the points in
// camera 2's view lie within 10 m and under 4 % beyond 30 m, so a uniform draw of 256 keeps about
// ten that far. Yet a degree of yaw moves a point by 0.17 m at 10 m, under a third of a satellite
// input pixel, and by 0.7 m at 40 m. This draw splits the depth range into equal bins and takes as
// many points from each as it holds up to an equal share, handing what a sparse bin leaves over
// to the others (water filling), so each range is heard about as often. `shuffled` is already in
// random order, so taking a bin's first points is a random draw from it.
std::vector<std::size_t> drawEvenlyOverRange(const std::vector<std::size_t>& shuffled,
                                             const std::vector<Eigen::Vector3f>& points,
                                             const PidlocDataConfig& config, std::size_t n) {
  constexpr int kBins = 8;
  std::array<std::vector<std::size_t>, kBins> bins;
  const double width = (config.max_depth - config.min_depth) / kBins;
  for (std::size_t i : shuffled) {
    const int b = int((points[i].z() - config.min_depth) / width);
    bins[std::size_t(std::clamp(b, 0, kBins - 1))].push_back(i);
  }
  std::vector<std::size_t> chosen;
  std::array<std::size_t, kBins> taken{};
  while (chosen.size() < n) {
    int open = 0;
    for (int b = 0; b < kBins; ++b) open += taken[b] < bins[b].size();
    // n <= shuffled.size(), so some bin is open until n are taken.
    const std::size_t share = std::max<std::size_t>(1, (n - chosen.size()) / std::size_t(open));
    for (int b = 0; b < kBins && chosen.size() < n; ++b) {
      const std::size_t take = std::min({share, bins[b].size() - taken[b], n - chosen.size()});
      chosen.insert(chosen.end(), bins[b].begin() + long(taken[b]),
                    bins[b].begin() + long(taken[b] + take));
      taken[b] += take;
    }
  }
  return chosen;
}
}  // namespace

PidlocFrame makeFrame(const PidlocDataConfig& config, const cv::Mat& ground_bgr,
                      const cv::Mat& satellite_bgr,
                      const std::vector<Eigen::Vector3f>& points_camera_all,
                      const Eigen::Matrix3d& K, const Eigen::Isometry3d& camera_to_vehicle,
                      double metres_per_pixel, const std::string& source,
                      std::uint64_t sample_seed) {
  PidlocFrame f;
  f.image_width = ground_bgr.cols;
  f.image_height = ground_bgr.rows;
  f.tile_size = satellite_bgr.cols;
  f.metres_per_pixel = metres_per_pixel;
  f.K = K;
  if (satellite_bgr.cols != satellite_bgr.rows) {
    throw DataError(source, "", "a square satellite tile",
                    fmt::format("{}x{}", satellite_bgr.cols, satellite_bgr.rows));
  }
  std::vector<std::size_t> in_view;
  for (std::size_t i = 0; i < points_camera_all.size(); ++i) {
    const Eigen::Vector3d p = points_camera_all[i].cast<double>();
    if (!(p.z() >= config.min_depth && p.z() <= config.max_depth)) continue;
    const Eigen::Vector3d uvw = K * p;
    const double u = uvw.x() / uvw.z(), v = uvw.y() / uvw.z();
    // Pixel centres at integers: the image spans [-0.5, W - 0.5).
    if (u >= -0.5 && u < f.image_width - 0.5 && v >= -0.5 && v < f.image_height - 0.5) {
      in_view.push_back(i);
    }
  }
  if (in_view.empty()) {
    throw DataError(source, "",
                    fmt::format("at least one LiDAR point in camera 2's field of view "
                                "(depth {}..{} m, inside the {}x{} image)",
                                config.min_depth, config.max_depth, f.image_width, f.image_height),
                    fmt::format("none of {} points", points_camera_all.size()));
  }
  if (int(in_view.size()) < config.min_points) {
    throw DataError(source, "",
                    fmt::format("at least data.min_points = {} LiDAR points in camera 2's view",
                                config.min_points),
                    std::to_string(in_view.size()));
  }
  std::mt19937_64 rng(sample_seed);
  std::vector<std::size_t> chosen;
  const std::size_t n = std::size_t(config.num_points);
  if (in_view.size() >= n) {
    std::shuffle(in_view.begin(), in_view.end(), rng);
    if (config.point_sampling == "range") {
      chosen = drawEvenlyOverRange(in_view, points_camera_all, config, n);
    } else {
      chosen.assign(in_view.begin(), in_view.begin() + long(n));
    }
  } else {
    chosen = in_view;
    std::uniform_int_distribution<std::size_t> pick(0, in_view.size() - 1);
    while (chosen.size() < n) chosen.push_back(in_view[pick(rng)]);
  }
  f.points_camera.reserve(n);
  f.points_vehicle.reserve(n);
  for (std::size_t i : chosen) {
    const Eigen::Vector3f& p = points_camera_all[i];
    f.points_camera.push_back(p);
    f.points_vehicle.push_back((camera_to_vehicle * p.cast<double>()).cast<float>());
  }
  if (config.point_order == "azimuth") {
    // Phi mixes across the point index; a fixed order (left to right in the vehicle frame, then
    // by range) gives the index a meaning, which random order would not.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::vector<float> key(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f& q = f.points_vehicle[i];
      key[i] = std::atan2(q.y(), q.x()) * 1000.0f + std::hypot(q.x(), q.y()) * 1e-3f;
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    std::vector<Eigen::Vector3f> pc, pv;
    for (std::size_t i : order) {
      pc.push_back(f.points_camera[i]);
      pv.push_back(f.points_vehicle[i]);
    }
    f.points_camera.swap(pc);
    f.points_vehicle.swap(pv);
  }
  f.ground = normaliseImage(ground_bgr, cv::Size(config.ground_width, config.ground_height));
  f.satellite =
      normaliseImage(satellite_bgr, cv::Size(config.satellite_size, config.satellite_size));
  return f;
}

}  // namespace pidloc
