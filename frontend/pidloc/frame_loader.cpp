#include "pidloc/frontend/pidloc/frame_loader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pidloc/frontend/io/data_error.h"
#include "pidloc/frontend/io/geodesy.h"
#include "pidloc/frontend/io/image.h"
#include "pidloc/frontend/io/kitti_calibration.h"
#include "pidloc/frontend/io/oxts.h"
#include "pidloc/frontend/io/point_cloud.h"
#include "pidloc/frontend/io/satellite_map.h"

namespace pidloc {
namespace fs = std::filesystem;

namespace {
// ImageNet statistics: what a pretrained VGG-16 encoder expects, harmless from scratch.
const cv::Scalar kMean(0.485, 0.456, 0.406), kStd(0.229, 0.224, 0.225);

struct Appearance {
  double brightness = 0.0, contrast = 1.0, saturation = 1.0;
};

// Applies the palette (channel order, gains) and an appearance to a normalised RGB image.
void recolour(cv::Mat& normalised, const std::array<int, 3>& order,
              const std::array<double, 3>& gain, const Appearance& look) {
  CV_Assert(normalised.type() == CV_32FC3);
  const cv::Mat& src = normalised;
  cv::Mat out(src.size(), CV_32FC3);
  // Mean luminance before the change, around which contrast scales.
  double mean_luma = 0.0;
  for (int r = 0; r < src.rows; ++r) {
    const cv::Vec3f* s = src.ptr<cv::Vec3f>(r);
    cv::Vec3f* o = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < src.cols; ++c) {
      cv::Vec3f rgb;
      for (int k = 0; k < 3; ++k) {
        const int from = order[std::size_t(k)];
        rgb[k] = float((s[c][from] * kStd[from] + kMean[from]) * gain[std::size_t(k)]);
      }
      o[c] = rgb;
      mean_luma += 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
    }
  }
  mean_luma /= double(std::max(1, src.rows * src.cols));
  for (int r = 0; r < out.rows; ++r) {
    cv::Vec3f* o = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < out.cols; ++c) {
      cv::Vec3f& rgb = o[c];
      const double luma = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
      for (int k = 0; k < 3; ++k) {
        double v = luma + look.saturation * (rgb[k] - luma);
        v = mean_luma + look.contrast * (v - mean_luma) + look.brightness;
        rgb[k] = float((std::clamp(v, 0.0, 1.0) - kMean[k]) / kStd[k]);
      }
    }
  }
  normalised = out;
}
}  // namespace

void jitterColours(PidlocFrame& frame, double strength, std::uint64_t seed) {
  if (strength <= 0.0) return;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(0.0, 1.0);
  std::array<int, 3> order{0, 1, 2};
  if (p(rng) < 0.5 * strength) std::shuffle(order.begin(), order.end(), rng);
  std::array<double, 3> gain{};
  for (double& g : gain) g = 1.0 + 0.3 * strength * u(rng);
  for (cv::Mat* image : {&frame.ground, &frame.satellite}) {
    Appearance look;
    look.brightness = 0.15 * strength * u(rng);
    look.contrast = 1.0 + 0.3 * strength * u(rng);
    look.saturation = 1.0 + 0.3 * strength * u(rng);
    recolour(*image, order, gain, look);
  }
}

cv::Mat normaliseImage(const cv::Mat& bgr, cv::Size size) {
  cv::Mat resized, rgb, f;
  if (bgr.size() == size) {
    resized = bgr;
  } else {
    cv::resize(bgr, resized, size, 0, 0, cv::INTER_AREA);
  }
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::subtract(f, kMean, f);
  cv::divide(f, kStd, f);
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

struct CrossViewFrames::Calibration {
  Eigen::Matrix3d K;
  cv::Size image_size;
  Eigen::Isometry3d camera_to_velo, camera_to_imu;
};

CrossViewFrames::CrossViewFrames(fs::path root, const std::string& split, PidlocDataConfig config)
    : root_(std::move(root)), layout_(root_), config_(std::move(config)) {
  entries_ = readSplitFile(layout_.splitFile(split));
  if (entries_.empty()) {
    throw DataError(layout_.splitFile(split).string(), "", "at least one frame", "an empty split");
  }
}

CrossViewFrames::~CrossViewFrames() = default;

const CrossViewFrames::Calibration& CrossViewFrames::calibration(const std::string& date) const {
  auto it = calibrations_.find(date);
  if (it != calibrations_.end()) return *it->second;
  const fs::path dir = root_ / "raw_data" / date;
  const CamToCamCalibration cam = readCamToCamCalibration(dir / "calib_cam_to_cam.txt");
  const RigidCalibration velo = readRigidCalibration(dir / "calib_velo_to_cam.txt");
  const RigidCalibration imu = readRigidCalibration(dir / "calib_imu_to_velo.txt");
  auto c = std::make_shared<Calibration>();
  c->K = cam.cameras[2].P_rect.leftCols<3>();
  c->image_size = cv::Size(int(std::lround(cam.cameras[2].rectified_size.x())),
                           int(std::lround(cam.cameras[2].rectified_size.y())));
  // x_cam2 = T_cam_velo x_velo and x_velo = T_velo_imu x_imu.
  const Eigen::Isometry3d cam_from_velo = velodyneToRectifiedCamera(cam, velo, 2);
  const Eigen::Isometry3d velo_from_imu = imu.transform();
  c->camera_to_velo = cam_from_velo.inverse();
  c->camera_to_imu = velo_from_imu.inverse() * c->camera_to_velo;
  return *calibrations_.emplace(date, c).first->second;
}

Pose2 splitOffset(const SplitEntry& e, const PidlocDataConfig& c) {
  return {e.shift_x.value_or(0.0) * c.shift_x_m, e.shift_y.value_or(0.0) * c.shift_y_m,
          e.theta.value_or(0.0) * c.shift_yaw_deg * M_PI / 180.0};
}

struct CrossViewFrames::DriveMap {
  SatelliteMap map;
  LocalEnuFrame enu;
};

const CrossViewFrames::DriveMap& CrossViewFrames::driveMap(const std::string& drive) const {
  auto it = maps_.find(drive);
  if (it != maps_.end()) return *it->second;
  const fs::path path = root_ / "satellite" / (drive + ".tif");
  if (!fs::exists(path)) {
    throw DataError(path.string(), "",
                    "the drive's satellite GeoTIFF, from which data.tiles: around-start cuts "
                    "tiles around the starting pose (a layout with only satmap/ tiles needs "
                    "data.tiles: ground-truth, or `pidloc eval --tiles ground-truth`)",
                    "no such file");
  }
  SatelliteMap map = SatelliteMap::open(path);
  if (!map.origin()) {
    throw DataError(path.string(), "metadata PIDLOC_ORIGIN_LAT/_LON/_ALT",
                    "the map's geodetic origin, to place the OXTS poses in it", "none");
  }
  if (std::abs(map.metresPerPixel() / config_.tile_metres_per_pixel - 1.0) > 0.01) {
    throw DataError(
        path.string(), "pixel size",
        fmt::format("data.tile_metres_per_pixel = {:.5f} m", config_.tile_metres_per_pixel),
        fmt::format("{:.5f} m", map.metresPerPixel()));
  }
  const GeodeticPoint origin = *map.origin();
  auto entry = std::make_shared<DriveMap>(DriveMap{std::move(map), LocalEnuFrame(origin)});
  return *maps_.emplace(drive, entry).first->second;
}

PidlocFrame CrossViewFrames::load(std::size_t i) const {
  return load(i, splitOffset(entries_.at(i), config_));
}

namespace {
// The side of a map piece holding every tile centred within margin_m of its centre, rounded out
// to whole pixels (a sub-pixel centre needs one more on each side).
int patchSide(int tile_size, double margin_m, double metres_per_pixel) {
  return tile_size + 2 * int(std::ceil(margin_m / metres_per_pixel)) + 2;
}
}  // namespace

PidlocFrame CrossViewFrames::load(std::size_t i, const Pose2& offset) const {
  // Only the start's own tile is needed: a piece of map around the start, not one around the
  // truth reaching as far as the start in every direction (which may leave a map that holds
  // the start's tile).
  return place(source(i, 0.0, offset.translation()), offset);
}

bool CrossViewFrames::mapCovers(std::size_t i, const Pose2& offset) const {
  if (config_.tiles != "around-start") return true;
  const SplitEntry& e = entries_.at(i);
  const OxtsPacket oxts =
      readOxtsPacket(layout_.rawDrive(e.date, e.drive) / "oxts" / "data" / (e.frame + ".txt"));
  const DriveMap& m = driveMap(e.drive);
  const Eigen::Vector2d start = m.enu.poseOf(oxts).translation().head<2>() + offset.translation();
  const int side = patchSide(config_.tile_size, 0.0, m.map.metresPerPixel());
  return m.map.covers(start, side, side);
}

FrameSource CrossViewFrames::source(std::size_t i, double margin_m,
                                    const Eigen::Vector2d& centre_offset) const {
  const SplitEntry& e = entries_.at(i);
  const Calibration& calib = calibration(e.date);
  const fs::path drive = layout_.rawDrive(e.date, e.drive);
  const cv::Mat ground = readImage(layout_.groundImage(e), calib.image_size);
  const bool around_start = config_.tiles == "around-start";
  const fs::path scan_path = drive / "velodyne_points" / "data" / (e.frame + ".bin");
  const PointCloud scan = readVelodyneScan(scan_path);
  const OxtsPacket oxts = readOxtsPacket(drive / "oxts" / "data" / (e.frame + ".txt"));
  const std::vector<Eigen::Vector3f> cam_points =
      transformPoints(scan, calib.camera_to_velo.inverse());
  std::uint64_t seed = 1469598103934665603ULL;
  for (unsigned char ch : e.name()) seed = (seed ^ ch) * 1099511628211ULL;
  FrameSource s;
  cv::Mat tile;
  if (around_start) {
    const DriveMap& m = driveMap(e.drive);
    const Pose3 imu = m.enu.poseOf(oxts);
    const Eigen::Matrix3d& r = imu.linear();
    s.truth_in_map =
        Pose2{imu.translation().x(), imu.translation().y(), std::atan2(r(1, 0), r(0, 0))};
    const int side = patchSide(config_.tile_size, margin_m, m.map.metresPerPixel());
    s.patch = m.map.patchAround(imu.translation().head<2>() + centre_offset, side, side);
    s.map_path = m.map.path().string();
    // makeFrame needs a tile of the right size; place() puts the real one in.
    tile = cv::Mat(config_.tile_size, config_.tile_size, CV_8UC3, cv::Scalar::all(0));
  } else {
    tile = readImage(layout_.satelliteTile(e), cv::Size(config_.tile_size, config_.tile_size));
  }
  s.frame = makeFrame(config_, ground, tile, cam_points, calib.K, calib.camera_to_imu,
                      config_.tile_metres_per_pixel, scan_path.string(), seed);
  s.frame.name = e.name();
  if (around_start) {
    s.frame.satellite = cv::Mat();
    s.frame.ground_truth = s.truth_in_map;
  } else {
    s.frame.ground_truth = Pose2{0.0, 0.0, wrapAngle(oxts.yaw)};
  }
  return s;
}

PidlocFrame CrossViewFrames::place(const FrameSource& s, const Pose2& offset) const {
  PidlocFrame f = s.frame;
  if (config_.tiles == "ground-truth") {
    f.initial = Pose2{f.ground_truth.x + offset.x, f.ground_truth.y + offset.y,
                      wrapAngle(f.ground_truth.yaw + offset.yaw)};
    return f;
  }
  // The tile frame's origin is the start: the truth sits at minus the perturbation.
  const Eigen::Vector2d start(s.truth_in_map.x + offset.x, s.truth_in_map.y + offset.y);
  if (!s.patch.covers(start, config_.tile_size, config_.tile_size)) {
    throw DataError(s.map_path,
                    fmt::format("frame {}, start ({:.2f}, {:.2f}) m", f.name, start.x(), start.y()),
                    "a starting pose whose tile lies inside the map piece loaded for the frame",
                    fmt::format("an offset of ({:.2f}, {:.2f}) m", offset.x, offset.y));
  }
  const SatelliteTile tile = s.patch.tileAround(start, config_.tile_size, config_.tile_size);
  f.satellite =
      normaliseImage(tile.image, cv::Size(config_.satellite_size, config_.satellite_size));
  f.ground_truth = Pose2{-offset.x, -offset.y, wrapAngle(s.truth_in_map.yaw)};
  f.initial = Pose2{0.0, 0.0, wrapAngle(s.truth_in_map.yaw + offset.yaw)};
  return f;
}

}  // namespace pidloc
