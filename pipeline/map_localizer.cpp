#include "pidloc/pipeline/map_localizer.h"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "pidloc/io/data_error.h"

namespace pidloc {
namespace {
constexpr double kDegree = M_PI / 180.0;

// Pixels of a BGR tile that are black in every band: GDAL's usual no-data value for imagery,
// and what a mosaic shows where it has no picture.
double noDataFraction(const cv::Mat& bgr) {
  std::vector<cv::Mat> bands;
  cv::split(bgr, bands);
  cv::Mat brightest;
  cv::max(bands[0], bands[1], brightest);
  cv::max(brightest, bands[2], brightest);
  return 1.0 - double(cv::countNonZero(brightest)) / double(brightest.total());
}
}  // namespace

MapLocalizer::MapLocalizer(const Sequence& sequence, const SatelliteMap& map,
                           const LocalizationConfig& config)
    : sequence_(sequence), map_(map), config_(config) {
  if (!sequence.vehicleFromLidar()) {
    throw DataError(sequence.path().string(), "",
                    "a KITTI raw drive (calib_imu_to_velo.txt gives the vehicle frame PIDLoc "
                    "estimates)",
                    "a " + sequence.layout() + " sequence");
  }
  vehicle_from_lidar_ = *sequence.vehicleFromLidar();
}

FixAttempt MapLocalizer::refine(std::size_t frame, const PointCloud* scan, const Pose2& start,
                                const PidlocLocalizer& model, GapKind* gap,
                                std::string* warning) const {
  FixAttempt fix;
  fix.predicted = start;
  const PidlocDataConfig& data = model.config().data;
  const Eigen::Vector2d centre = fix.predicted.translation();
  auto skip = [&](GapKind kind, const std::string& why) {
    *gap = kind;
    *warning = fmt::format("frame {}: no PIDLoc fix: {}", frame, why);
    return fix;
  };
  if (!scan) return skip(GapKind::kScan, "the scan is unreadable");
  if (!map_.covers(centre, data.tile_size, data.tile_size)) {
    return skip(GapKind::kMap, fmt::format("the satellite map {} does not cover ({:.1f}, {:.1f}) m",
                                           map_.path().string(), centre.x(), centre.y()));
  }
  SatelliteTile tile;
  try {
    tile = map_.tileAround(centre, data.tile_size, data.tile_size);
  } catch (const DataError& e) {
    return skip(GapKind::kMap, e.what());  // an unreadable block of the GeoTIFF
  }
  const double nodata = noDataFraction(tile.image);
  if (nodata > config_.max_nodata_fraction) {
    return skip(GapKind::kMap, fmt::format("{:.0f} % of the satellite tile at ({:.1f}, {:.1f}) m "
                                           "has no data",
                                           100.0 * nodata, centre.x(), centre.y()));
  }
  if (!sequence_.hasImage(frame)) return skip(GapKind::kImage, "the camera image is missing");
  cv::Mat image;
  try {
    image = sequence_.image(frame);
  } catch (const DataError& e) {
    return skip(GapKind::kImage, e.what());
  }
  PidlocFrame input;
  try {
    const Pose3& velo_to_camera = sequence_.camera().velo_to_camera;
    input = makeFrame(data, image, tile.image, transformPoints(*scan, velo_to_camera),
                      sequence_.camera().K, vehicle_from_lidar_ * velo_to_camera.inverse(),
                      tile.metres_per_pixel,
                      sequence_.path().string() + fmt::format(" frame {}", frame), frame);
  } catch (const DataError& e) {
    return skip(GapKind::kView, e.what());  // too few LiDAR points in the camera's view
  }
  // The tile is centred on the start: PIDLoc starts at (0, 0, start yaw) in its frame.
  input.initial = Pose2{0.0, 0.0, fix.predicted.yaw};
  input.ground_truth = input.initial;
  const PidlocResult result = model.localize(input);
  fix.measured = Pose2{centre.x() + result.pose.x, centre.y() + result.pose.y, result.pose.yaw};
  if (!result.covariance) return fix;  // the wide model has no covariance head
  const double floor_yaw = config_.floor_sigma_yaw_deg * kDegree;
  // The network computes in float: symmetrize before the factor checks it.
  fix.covariance = 0.5 * (*result.covariance + result.covariance->transpose());
  fix.covariance.diagonal() +=
      Eigen::Vector3d(std::pow(config_.floor_sigma_xy_m, 2), std::pow(config_.floor_sigma_xy_m, 2),
                      floor_yaw * floor_yaw);
  return fix;
}

}  // namespace pidloc
