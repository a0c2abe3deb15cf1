#include "pidloc/frontend/training/frame_loader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pidloc/io/data_error.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/io/image.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/point_cloud.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/sequence.h"

namespace pidloc {
namespace fs = std::filesystem;

namespace {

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
        rgb[k] =
            float((s[c][from] * kImageNetStd[from] + kImageNetMean[from]) * gain[std::size_t(k)]);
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
        rgb[k] = float((std::clamp(v, 0.0, 1.0) - kImageNetMean[k]) / kImageNetStd[k]);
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

const CrossViewFrames::DriveMap& CrossViewFrames::driveMap(const std::string& date,
                                                           const std::string& drive) const {
  auto it = maps_.find(drive);
  if (it != maps_.end()) return *it->second;
  const fs::path path = root_ / "satellite" / (drive + ".tif");
  if (!fs::exists(path)) {
    throw DataError(path.string(), "",
                    "the drive's satellite map, from which data.tiles: around-start cuts tiles "
                    "around the starting pose (for a layout with only satmap/ tiles, `pidloc "
                    "mosaic --data ROOT` makes it; or use data.tiles: ground-truth, `pidloc eval "
                    "--tiles ground-truth`)",
                    "no such file");
  }
  // Any raster in any CRS, as in `pidloc run`: one without pidloc's frame is warped into the
  // frame at the drive's first OXTS packet, at the model's pixel size.
  const std::vector<fs::path> packets =
      listFrames(layout_.rawDrive(date, drive) / "oxts" / "data", ".txt");
  const OxtsPacket first = readOxtsPacket(packets.front());
  SatelliteMap map = SatelliteMap::open(
      path, MapFrameRequest{{first.lat, first.lon, first.alt}, config_.tile_metres_per_pixel});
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
  const DriveMap& m = driveMap(e.date, e.drive);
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
    const DriveMap& m = driveMap(e.date, e.drive);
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