#include "pidloc/sim/simulator.h"

#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "pidloc/geometry/lie.h"
#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/elevation_map.h"
#include "pidloc/io/image.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/timestamps.h"
#include "pidloc/sim/drive_path.h"
#include "pidloc/sim/kitti_rig.h"
#include "pidloc/sim/previews.h"
#include "pidloc/sim/random.h"
#include "pidloc/sim/world.h"

namespace pidloc::sim {
namespace fs = std::filesystem;
namespace {
// 2026-01-01 12:00:00 UTC: the simulated drives' clock starts here.
constexpr std::int64_t kEpoch = 1767268800;

// OXTS packet of frame i: the pose through LocalEnuFrame, velocities and rates by differences.
OxtsPacket oxtsPacket(const DrivePath& path, std::size_t i, const LocalEnuFrame& enu) {
  OxtsPacket p;
  enu.setPose(path.imu_poses[i], &p);
  const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(path.size() - 1, i + 1);
  const double dt = b > a ? path.times[b] - path.times[a] : 0.1;
  const Pose3& pa = path.imu_poses[a];
  const Pose3& pb = path.imu_poses[b];
  const Eigen::Matrix3d r = path.imu_poses[i].linear();
  const Eigen::Vector3d v_map =
      b > a ? Eigen::Vector3d((pb.translation() - pa.translation()) / dt) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d v_body = r.transpose() * v_map;
  const Eigen::Vector3d v_local =
      enu.localToOriginRotation({p.lat, p.lon, p.alt}).transpose() * v_map;
  const Eigen::Vector3d w_body =
      b > a ? Eigen::Vector3d(logSO3(pa.linear().transpose() * pb.linear()) / dt)
            : Eigen::Vector3d::Zero();
  Eigen::Vector3d a_map = Eigen::Vector3d::Zero();
  if (i > 0 && i + 1 < path.size()) {
    const double h = 0.5 * (path.times[i + 1] - path.times[i - 1]);
    a_map = (path.imu_poses[i + 1].translation() - 2.0 * path.imu_poses[i].translation() +
             path.imu_poses[i - 1].translation()) /
            (h * h);
  }
  // An accelerometer also feels gravity, as a reading of +9.81 upwards.
  const Eigen::Vector3d f_body = r.transpose() * (a_map + Eigen::Vector3d(0, 0, 9.80665));
  p.vn = v_local.y();
  p.ve = v_local.x();
  p.vf = v_body.x();
  p.vl = v_body.y();
  p.vu = v_body.z();
  p.ax = p.af = f_body.x();
  p.ay = p.al = f_body.y();
  p.az = p.au = f_body.z();
  p.wx = p.wf = w_body.x();
  p.wy = p.wl = w_body.y();
  p.wz = p.wu = w_body.z();
  p.pos_accuracy = 0.02;
  p.vel_accuracy = 0.01;
  p.navstat = 4;
  p.numsats = 11;
  p.posmode = p.velmode = p.orimode = 6;
  return p;
}

// The terrain's altitudes on the DEM grid from `top_left` to the ground's far corner, with the
// configured smooth error.
cv::Mat terrainAltitudes(const GroundMap& ground, const Eigen::Vector2d& top_left,
                         const SimulationConfig& config, std::uint64_t error_seed) {
  const double mpp = config.dem_metres_per_pixel;
  const int cols = int(std::ceil((ground.maxCorner().x() - top_left.x()) / mpp)),
            rows = int(std::ceil((top_left.y() - ground.minCorner().y()) / mpp));
  constexpr double kErrorCell = 25.0;  // m
  // Value noise is uniform on [0, 1] at the lattice points: sd 1/sqrt(12), mean 1/2.
  const double scale = config.dem_error_m * std::sqrt(12.0);
  cv::Mat altitudes(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d p = top_left + mpp * Eigen::Vector2d(c + 0.5, -(r + 0.5));
      const double error =
          scale *
          (valueNoise(float(p.x() / kErrorCell), float(p.y() / kErrorCell), error_seed) - 0.5);
      altitudes.at<float>(r, c) =
          float(ElevationMap::altitude(ground.heightAt(p.cast<float>()) + error, p, config.origin));
    }
  }
  return altitudes;
}

std::size_t driveStart(const SimulationConfig& config, int drive, std::size_t trajectory_size) {
  const std::size_t span = trajectory_size - config.frames;  // valid starts are 0..span
  const std::size_t wanted = config.start + std::size_t(drive) * config.frames;
  return wanted <= span ? wanted : (wanted * 7919) % (span + 1);
}

nlohmann::json styleJson(const WorldStyle& s) {
  return {{"lane_width_m", s.lane_width},
          {"parking_width_m", s.parking_width},
          {"sidewalk_width_m", s.sidewalk_width},
          {"building_frontage", s.building_frontage},
          {"height_range_m", {s.height_min, s.height_max}},
          {"gable_probability", s.gable_probability},
          {"identical_row_probability", s.identical_row_probability},
          {"tree_row_probability", s.tree_row_probability},
          {"tree_spacing_m", s.tree_spacing},
          {"satellite_blur_px", s.sat_blur_px},
          {"satellite_jpeg_quality", s.sat_jpeg_quality},
          {"satellite_shift_m", s.sat_shift_m},
          {"satellite_rotation_deg", s.sat_rotation_deg}};
}
}  // namespace

std::string driveName(const SimulationConfig& config, int index) {
  return fmt::format("{}_drive_{:04d}_sync", config.date, index + 1);
}

SimulationSummary simulate(const Trajectory& camera_trajectory, const std::vector<double>& times,
                           const SimulationConfig& config, const fs::path& out,
                           const std::function<void(std::size_t, std::size_t)>& progress) {
  if (config.frames == 0) throw std::invalid_argument("simulate: --frames must be at least 1");
  if (config.same_area_drives + config.cross_area_drives < 1)
    throw std::invalid_argument("simulate: no drive requested");
  if (camera_trajectory.size() < config.frames + config.start) {
    throw std::invalid_argument(fmt::format(
        "simulate: {} frames from frame {} need a trajectory of at least {} poses; it has {}",
        config.frames, config.start, config.frames + config.start, camera_trajectory.size()));
  }
  requireNewOrEmptyFolder(out);
  const auto started = std::chrono::steady_clock::now();
  SimulationSummary summary;
  writeFolderAtomically(out, [&](const fs::path& staging) {
    const KittiRig rig =
        kittiRig().withImageSize(config.image_size.width, config.image_size.height);
    const fs::path raw_date = staging / "raw_data" / config.date;
    writeCamToCamCalibration(raw_date / "calib_cam_to_cam.txt", rig.cam_to_cam);
    writeRigidCalibration(raw_date / "calib_velo_to_cam.txt", rig.velo_to_cam);
    writeRigidCalibration(raw_date / "calib_imu_to_velo.txt", rig.imu_to_velo);
    const Pose3 imu_from_velo = rig.imuToVelodyne().inverse();
    const Pose3 velo_from_camera = rig.velodyneToCamera2().inverse();
    const Eigen::Matrix3d K = rig.camera2Intrinsics();
    const LocalEnuFrame enu(config.origin);

    const int drives = config.same_area_drives + config.cross_area_drives;
    const std::size_t total = config.frames * std::size_t(drives);
    std::vector<SplitEntry> train, test1, test2;
    nlohmann::json drive_json = nlohmann::json::array();
    std::size_t done = 0;
    for (int d = 0; d < drives; ++d) {
      const bool cross_area = d >= config.same_area_drives;
      const std::string drive = driveName(config, d);
      // Same-area drives share the area seed; each cross-area drive is an area of its own.
      const std::uint64_t area_seed = cross_area
                                          ? hashKey(config.seed, 0xc0ffeeULL, std::uint64_t(d))
                                          : hashKey(config.seed, 0xa7eaULL);
      const std::uint64_t layout_seed = hashKey(config.seed, 0x1a70u, std::uint64_t(d));
      const WorldStyle style = drawWorldStyle(area_seed);
      const std::size_t start = driveStart(config, d, camera_trajectory.size());
      std::mt19937_64 heading_rng(hashKey(config.seed, 0x4eadULL, std::uint64_t(d)));
      const double heading = d == 0
                                 ? config.initial_heading_deg * M_PI / 180.0
                                 : std::uniform_real_distribution<double>(-M_PI, M_PI)(heading_rng);
      const DrivePath path =
          drivePathFromKitti(camera_trajectory, times, start, config.frames, heading, rig);
      // The world reaches at least half a satellite tile and start_reach_m beyond the drive, so
      // every tile, around the truth or a perturbed start, is covered.
      GroundMapConfig ground = config.ground;
      ground.margin =
          std::max(ground.margin, 0.5 * config.tile_size * config.satellite_metres_per_pixel +
                                      config.start_reach_m + 5.0);
      const World world(path, style, layout_seed, ground);

      // The satellite orthophoto covering the drive, as a GeoTIFF, then tiles cut from it.
      const double mpp = config.satellite_metres_per_pixel;
      const Eigen::Vector2d lo = world.ground().minCorner(), hi = world.ground().maxCorner();
      const Eigen::Vector2d top_left(std::floor(lo.x()), std::ceil(hi.y()));
      const int cols = int(std::ceil((hi.x() - top_left.x()) / mpp)),
                rows = int(std::ceil((top_left.y() - lo.y()) / mpp));
      const cv::Mat ortho = renderSatellite(world, top_left, cols, rows, mpp);
      const fs::path tif = staging / "satellite" / (drive + ".tif");
      fs::create_directories(tif.parent_path());
      SatelliteMap::write(tif, ortho, config.origin, mpp, top_left);
      const SatelliteMap map = SatelliteMap::open(tif);
      const fs::path dem = staging / "satellite" / (drive + "_dem.tif");
      ElevationMap::write(
          dem, terrainAltitudes(world.ground(), top_left, config, hashKey(layout_seed, 0xde3ULL)),
          config.origin, config.dem_metres_per_pixel, top_left);

      const fs::path root = raw_date / drive;
      writeOxtsDataFormat(root / "oxts" / "dataformat.txt");
      std::vector<Timestamp> stamps;
      std::mt19937_64 split_rng(hashKey(config.seed, 0x5917ULL, std::uint64_t(d)));
      std::uniform_real_distribution<double> shift(-1.0, 1.0);
      for (std::size_t i = 0; i < config.frames; ++i) {
        const std::string frame = fmt::format("{:010d}", i);
        const Pose3& map_from_imu = path.imu_poses[i];
        const Pose3 map_from_velo = map_from_imu * imu_from_velo;
        const std::uint64_t key = hashKey(config.seed, std::uint64_t(d) << 32 | i);
        // The car's motion over one sweep (10 Hz), from its neighbouring frames: the scan is
        // distorted the way KITTI's are.
        const std::size_t before = i == 0 ? 0 : i - 1, after = std::min(path.size() - 1, i + 1);
        Vector6d sweep = Vector6d::Zero();
        if (after > before) {
          const Pose3 motion = (path.imu_poses[before] * imu_from_velo).inverse() *
                               (path.imu_poses[after] * imu_from_velo);
          sweep = logSE3(motion) * (0.1 / (path.times[after] - path.times[before]));
        }
        const PointCloud scan = scanLidar(world, map_from_velo, config.lidar, key, nullptr, sweep);
        writeVelodyneScan(root / "velodyne_points" / "data" / (frame + ".bin"), scan);
        const cv::Mat image = renderCamera(world, map_from_velo * velo_from_camera, K,
                                           config.image_size, config.camera, key + 1);
        writeImage(root / "image_02" / "data" / (frame + ".png"), image);
        writeOxtsPacket(root / "oxts" / "data" / (frame + ".txt"), oxtsPacket(path, i, enu));
        const SatelliteTile tile = map.tileAround(map_from_imu.translation().head<2>(),
                                                  config.tile_size, config.tile_size);
        writeImage(staging / "satmap" / config.date / drive / (frame + ".png"), tile.image);
        if (i == config.frames / 2) {  // pictures of the middle frame, for people
          const fs::path previews = staging / "previews" / drive;
          writeImage(previews / "camera.png", image);
          writeImage(previews / "lidar_birds_eye.png", lidarBirdsEye(scan));
          writeImage(previews / "satellite_tile_pose.png",
                     tileWithPose(tile, map_from_imu, scan, map_from_velo));
          writeImage(previews / "satellite_map_path.png",
                     mapWithPath(ortho, top_left, mpp, path.imu_poses));
        }
        stamps.push_back(Timestamp::fromSeconds(double(kEpoch) + 3600.0 * d + path.times[i]));

        SplitEntry entry{config.date, drive, frame, std::nullopt, std::nullopt, std::nullopt};
        const double a = shift(split_rng), b = shift(split_rng), c = shift(split_rng);
        // Held-out blocks of consecutive frames (50, or a tenth of a short drive), so test1
        // frames are not the neighbours of training frames.
        const std::size_t block =
            std::max<std::size_t>(1, std::min<std::size_t>(50, config.frames / 10));
        const std::size_t period =
            std::size_t(std::max(1.0, std::round(1.0 / config.test_fraction)));
        const bool held_out = (i / block) % period == period - 1;
        if (cross_area || held_out) {
          entry.shift_x = a;
          entry.shift_y = b;
          entry.theta = c;
          (cross_area ? test2 : test1).push_back(entry);
        } else {
          train.push_back(entry);
        }
        if (progress) progress(++done, total);
      }
      for (const char* sensor : {"velodyne_points", "image_02", "oxts"})
        writeTimestamps(root / sensor / "timestamps.txt", stamps);
      // Ground truth in the KITTI odometry convention: LiDAR poses relative to the first scan.
      Trajectory truth;
      const Pose3 first_velo_inverse = (path.imu_poses.front() * imu_from_velo).inverse();
      for (std::size_t i = 0; i < path.size(); ++i) {
        truth.poses.push_back(first_velo_inverse * path.imu_poses[i] * imu_from_velo);
        truth.stamps.push_back(path.times[i]);
      }
      writeTrajectory(staging / "ground_truth" / (drive + ".txt"), truth, TrajectoryFormat::kKitti);
      writeTrajectory(staging / "ground_truth" / (drive + ".tum"), truth, TrajectoryFormat::kTum);
      const WorldStats& stats = world.stats();
      drive_json.push_back({{"name", drive},
                            {"area", cross_area ? "cross" : "same"},
                            {"area_seed", area_seed},
                            {"layout_seed", layout_seed},
                            {"trajectory_start", start},
                            {"initial_heading_deg", heading * 180.0 / M_PI},
                            {"satellite",
                             {{"file", "satellite/" + drive + ".tif"},
                              {"width", cols},
                              {"height", rows},
                              {"metres_per_pixel", mpp}}},
                            {"dem",
                             {{"file", "satellite/" + drive + "_dem.tif"},
                              {"metres_per_pixel", config.dem_metres_per_pixel},
                              {"error_m", config.dem_error_m}}},
                            {"world",
                             {{"buildings", stats.buildings},
                              {"identical_house_rows", stats.identical_rows},
                              {"trees", stats.trees},
                              {"tree_rows", stats.tree_rows},
                              {"hedges", stats.hedges},
                              {"parked_cars", stats.cars},
                              {"poles", stats.poles},
                              {"triangles", stats.triangles}}},
                            {"style", styleJson(style)}});
      summary.drives.push_back(drive);
    }
    if (!train.empty()) writeSplitFile(staging / "train_files.txt", train);
    if (!test1.empty()) writeSplitFile(staging / "test1_files.txt", test1);
    if (!test2.empty()) writeSplitFile(staging / "test2_files.txt", test2);
    const nlohmann::json meta = {
        {"generator", "pidloc simulate"},
        {"seed", config.seed},
        {"frames_per_drive", config.frames},
        {"origin",
         {{"lat", config.origin.lat}, {"lon", config.origin.lon}, {"alt", config.origin.alt}}},
        {"map_frame", "East-North-Up at origin; satellite GeoTIFFs use +proj=ortho at origin"},
        {"split_shift_scale", {{"x_m", 20.0}, {"y_m", 20.0}, {"theta_deg", 10.0}}},
        {"drives", drive_json}};
    writeFileAtomically(staging / "simulation.json", meta.dump(2) + "\n");
    summary.frames = total;
  });
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace pidloc::sim
