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
// One drive before it is rendered: its area and layout, its stretch of the trajectory and its
// heading.
struct DrivePlan {
  std::string name;
  bool cross_area = false;
  std::uint64_t area_seed = 0, layout_seed = 0;
  WorldStyle style;
  std::size_t start = 0;
  double heading = 0.0;  // rad
  DrivePath path;
};

DrivePlan planDrive(const Trajectory& camera_trajectory, const std::vector<double>& times,
                    const SimulationConfig& config, int d, const KittiRig& rig) {
  DrivePlan plan;
  plan.cross_area = d >= config.same_area_drives;
  plan.name = driveName(config, d);
  // Same-area drives share the area seed; each cross-area drive is an area of its own.
  plan.area_seed = plan.cross_area ? hashKey(config.seed, 0xc0ffeeULL, std::uint64_t(d))
                                   : hashKey(config.seed, 0xa7eaULL);
  plan.layout_seed = hashKey(config.seed, 0x1a70u, std::uint64_t(d));
  plan.style = drawWorldStyle(plan.area_seed);
  plan.start = driveStart(config, d, camera_trajectory.size());
  std::mt19937_64 heading_rng(hashKey(config.seed, 0x4eadULL, std::uint64_t(d)));
  plan.heading = d == 0 ? config.initial_heading_deg * M_PI / 180.0
                        : std::uniform_real_distribution<double>(-M_PI, M_PI)(heading_rng);
  plan.path =
      drivePathFromKitti(camera_trajectory, times, plan.start, config.frames, plan.heading, rig);
  return plan;
}

// The world reaches at least half a satellite tile and start_reach_m beyond the drive, so every
// tile, around the truth or a perturbed start, is covered.
World buildWorld(const DrivePlan& plan, const SimulationConfig& config) {
  GroundMapConfig ground = config.ground;
  ground.margin =
      std::max(ground.margin, 0.5 * config.tile_size * config.satellite_metres_per_pixel +
                                  config.start_reach_m + 5.0);
  return World(plan.path, plan.style, plan.layout_seed, ground);
}

// The satellite orthophoto covering the drive and its terrain model, as GeoTIFFs.
struct DriveMaps {
  cv::Mat ortho;
  Eigen::Vector2d top_left;
  int cols = 0, rows = 0;
};

DriveMaps writeMaps(const World& world, const DrivePlan& plan, const SimulationConfig& config,
                    const fs::path& staging) {
  DriveMaps maps;
  const double mpp = config.satellite_metres_per_pixel;
  const Eigen::Vector2d lo = world.ground().minCorner(), hi = world.ground().maxCorner();
  maps.top_left = Eigen::Vector2d(std::floor(lo.x()), std::ceil(hi.y()));
  maps.cols = int(std::ceil((hi.x() - maps.top_left.x()) / mpp));
  maps.rows = int(std::ceil((maps.top_left.y() - lo.y()) / mpp));
  maps.ortho = renderSatellite(world, maps.top_left, maps.cols, maps.rows, mpp);
  const fs::path tif = staging / "satellite" / (plan.name + ".tif");
  fs::create_directories(tif.parent_path());
  SatelliteMap::write(tif, maps.ortho, config.origin, mpp, maps.top_left);
  ElevationMap::write(
      staging / "satellite" / (plan.name + "_dem.tif"),
      terrainAltitudes(world.ground(), maps.top_left, config, hashKey(plan.layout_seed, 0xde3ULL)),
      config.origin, config.dem_metres_per_pixel, maps.top_left);
  return maps;
}

// The fixed parts of the rig every frame is rendered with.
struct RigFrames {
  Pose3 imu_from_velo, velo_from_camera;
  Eigen::Matrix3d K;
};

// Frame i of a drive: its scan (distorted by the car's motion over the sweep, as KITTI's are),
// camera image, OXTS packet and satellite tile; pictures of the middle frame for people.
void writeFrame(const World& world, const DrivePlan& plan, const DriveMaps& maps,
                const SatelliteMap& map, const SimulationConfig& config, const RigFrames& rig,
                const LocalEnuFrame& enu, int d, std::size_t i, const fs::path& staging,
                const fs::path& root) {
  const DrivePath& path = plan.path;
  const std::string frame = fmt::format("{:010d}", i);
  const Pose3& map_from_imu = path.imu_poses[i];
  const Pose3 map_from_velo = map_from_imu * rig.imu_from_velo;
  const std::uint64_t key = hashKey(config.seed, std::uint64_t(d) << 32 | i);
  // The car's motion over one sweep (10 Hz), from its neighbouring frames.
  const std::size_t before = i == 0 ? 0 : i - 1, after = std::min(path.size() - 1, i + 1);
  Vector6d sweep = Vector6d::Zero();
  if (after > before) {
    const Pose3 motion = (path.imu_poses[before] * rig.imu_from_velo).inverse() *
                         (path.imu_poses[after] * rig.imu_from_velo);
    sweep = logSE3(motion) * (0.1 / (path.times[after] - path.times[before]));
  }
  const PointCloud scan = scanLidar(world, map_from_velo, config.lidar, key, nullptr, sweep);
  writeVelodyneScan(root / "velodyne_points" / "data" / (frame + ".bin"), scan);
  const cv::Mat image = renderCamera(world, map_from_velo * rig.velo_from_camera, rig.K,
                                     config.image_size, config.camera, key + 1);
  writeImage(root / "image_02" / "data" / (frame + ".png"), image);
  writeOxtsPacket(root / "oxts" / "data" / (frame + ".txt"), oxtsPacket(path, i, enu));
  const SatelliteTile tile =
      map.tileAround(map_from_imu.translation().head<2>(), config.tile_size, config.tile_size);
  writeImage(staging / "satmap" / config.date / plan.name / (frame + ".png"), tile.image);
  if (i == config.frames / 2) {
    const fs::path previews = staging / "previews" / plan.name;
    writeImage(previews / "camera.png", image);
    writeImage(previews / "lidar_birds_eye.png", lidarBirdsEye(scan));
    writeImage(previews / "satellite_tile_pose.png",
               tileWithPose(tile, map_from_imu, scan, map_from_velo));
    writeImage(
        previews / "satellite_map_path.png",
        mapWithPath(maps.ortho, maps.top_left, config.satellite_metres_per_pixel, path.imu_poses));
  }
}

// The cross-view splits: a same-area drive's frames train, but for held-out blocks of
// consecutive frames (50, or a tenth of a short drive: test1 frames are not the neighbours of
// training frames); a cross-area drive is test2. Test frames carry their start's perturbation.
struct Splits {
  std::vector<SplitEntry> train, test1, test2;

  void add(const SimulationConfig& config, const DrivePlan& plan, std::size_t i,
           std::mt19937_64& rng) {
    std::uniform_real_distribution<double> shift(-1.0, 1.0);
    SplitEntry entry{config.date,  plan.name,    fmt::format("{:010d}", i),
                     std::nullopt, std::nullopt, std::nullopt};
    const double a = shift(rng), b = shift(rng), c = shift(rng);
    const std::size_t block =
        std::max<std::size_t>(1, std::min<std::size_t>(50, config.frames / 10));
    const std::size_t period = std::size_t(std::max(1.0, std::round(1.0 / config.test_fraction)));
    const bool held_out = (i / block) % period == period - 1;
    if (!plan.cross_area && !held_out) {
      train.push_back(entry);
      return;
    }
    entry.shift_x = a;
    entry.shift_y = b;
    entry.theta = c;
    (plan.cross_area ? test2 : test1).push_back(entry);
  }

  void write(const fs::path& staging) const {
    if (!train.empty()) writeSplitFile(staging / "train_files.txt", train);
    if (!test1.empty()) writeSplitFile(staging / "test1_files.txt", test1);
    if (!test2.empty()) writeSplitFile(staging / "test2_files.txt", test2);
  }
};

// Ground truth in the KITTI odometry convention: LiDAR poses relative to the first scan.
void writeDriveTruth(const DrivePlan& plan, const Pose3& imu_from_velo, const fs::path& staging) {
  const DrivePath& path = plan.path;
  Trajectory truth;
  const Pose3 first_velo_inverse = (path.imu_poses.front() * imu_from_velo).inverse();
  for (std::size_t i = 0; i < path.size(); ++i) {
    truth.poses.push_back(first_velo_inverse * path.imu_poses[i] * imu_from_velo);
    truth.stamps.push_back(path.times[i]);
  }
  writeTrajectory(staging / "ground_truth" / (plan.name + ".txt"), truth, TrajectoryFormat::kKitti);
  writeTrajectory(staging / "ground_truth" / (plan.name + ".tum"), truth, TrajectoryFormat::kTum);
}

nlohmann::json driveJson(const DrivePlan& plan, const DriveMaps& maps, const World& world,
                         const SimulationConfig& config) {
  const WorldStats& stats = world.stats();
  return {{"name", plan.name},
          {"area", plan.cross_area ? "cross" : "same"},
          {"area_seed", plan.area_seed},
          {"layout_seed", plan.layout_seed},
          {"trajectory_start", plan.start},
          {"initial_heading_deg", plan.heading * 180.0 / M_PI},
          {"satellite",
           {{"file", "satellite/" + plan.name + ".tif"},
            {"width", maps.cols},
            {"height", maps.rows},
            {"metres_per_pixel", config.satellite_metres_per_pixel}}},
          {"dem",
           {{"file", "satellite/" + plan.name + "_dem.tif"},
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
          {"style", styleJson(plan.style)}};
}

void writeMetadata(const SimulationConfig& config, const nlohmann::json& drives,
                   const fs::path& staging) {
  const nlohmann::json meta = {
      {"generator", "pidloc simulate"},
      {"seed", config.seed},
      {"frames_per_drive", config.frames},
      {"origin",
       {{"lat", config.origin.lat}, {"lon", config.origin.lon}, {"alt", config.origin.alt}}},
      {"map_frame", "East-North-Up at origin; satellite GeoTIFFs use +proj=ortho at origin"},
      {"split_shift_scale", {{"x_m", 20.0}, {"y_m", 20.0}, {"theta_deg", 10.0}}},
      {"drives", drives}};
  writeFileAtomically(staging / "simulation.json", meta.dump(2) + "\n");
}

void requireValid(const SimulationConfig& config, const Trajectory& camera_trajectory) {
  if (config.frames == 0) throw std::invalid_argument("simulate: --frames must be at least 1");
  if (config.same_area_drives + config.cross_area_drives < 1)
    throw std::invalid_argument("simulate: no drive requested");
  if (camera_trajectory.size() < config.frames + config.start) {
    throw std::invalid_argument(fmt::format(
        "simulate: {} frames from frame {} need a trajectory of at least {} poses; it has {}",
        config.frames, config.start, config.frames + config.start, camera_trajectory.size()));
  }
}
}  // namespace

std::string driveName(const SimulationConfig& config, int index) {
  return fmt::format("{}_drive_{:04d}_sync", config.date, index + 1);
}

SimulationSummary simulate(const Trajectory& camera_trajectory, const std::vector<double>& times,
                           const SimulationConfig& config, const fs::path& out,
                           const std::function<void(std::size_t, std::size_t)>& progress) {
  requireValid(config, camera_trajectory);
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
    const RigFrames frames{rig.imuToVelodyne().inverse(), rig.velodyneToCamera2().inverse(),
                           rig.camera2Intrinsics()};
    const LocalEnuFrame enu(config.origin);
    const int drives = config.same_area_drives + config.cross_area_drives;
    const std::size_t total = config.frames * std::size_t(drives);
    Splits splits;
    nlohmann::json drive_json = nlohmann::json::array();
    std::size_t done = 0;
    for (int d = 0; d < drives; ++d) {
      const DrivePlan plan = planDrive(camera_trajectory, times, config, d, rig);
      const World world = buildWorld(plan, config);
      const DriveMaps maps = writeMaps(world, plan, config, staging);
      const SatelliteMap map = SatelliteMap::open(staging / "satellite" / (plan.name + ".tif"));
      const fs::path root = raw_date / plan.name;
      writeOxtsDataFormat(root / "oxts" / "dataformat.txt");
      std::vector<Timestamp> stamps;
      std::mt19937_64 split_rng(hashKey(config.seed, 0x5917ULL, std::uint64_t(d)));
      for (std::size_t i = 0; i < config.frames; ++i) {
        writeFrame(world, plan, maps, map, config, frames, enu, d, i, staging, root);
        stamps.push_back(Timestamp::fromSeconds(double(kEpoch) + 3600.0 * d + plan.path.times[i]));
        splits.add(config, plan, i, split_rng);
        if (progress) progress(++done, total);
      }
      for (const char* sensor : {"velodyne_points", "image_02", "oxts"})
        writeTimestamps(root / sensor / "timestamps.txt", stamps);
      writeDriveTruth(plan, frames.imu_from_velo, staging);
      drive_json.push_back(driveJson(plan, maps, world, config));
      summary.drives.push_back(plan.name);
    }
    splits.write(staging);
    writeMetadata(config, drive_json, staging);
    summary.frames = total;
  });
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace pidloc::sim
