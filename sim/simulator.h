#pragma once
// The simulator's pipeline: drive paths from a real KITTI trajectory, one World per drive, and
// every sensor written in the real layouts:
//
//   OUT/raw_data/<date>/calib_{cam_to_cam,velo_to_cam,imu_to_velo}.txt      (KITTI's real rig)
//   OUT/raw_data/<date>/<date>_drive_NNNN_sync/{image_02,velodyne_points,oxts}/...
//   OUT/satmap/<date>/<drive>/<frame>.png      512x512 tiles centred on each frame's GPS point
//   OUT/satellite/<drive>.tif                  GeoTIFF orthophoto covering the drive
//   OUT/{train,test1,test2}_files.txt          training / same-area / cross-area splits
//   OUT/ground_truth/<drive>.{txt,tum}          LiDAR poses relative to the first scan (KITTI, TUM)
//   OUT/previews/<drive>/*.png                 camera, LiDAR bird's-eye, tile with pose, map with
//   path OUT/simulation.json                        seeds, styles and world statistics
//
// Drives of the same area share an area seed (one style, different layouts); cross-area drives
// each get an area of their own, so their style is one the training never saw.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "pidloc/io/cross_view.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/sim/ground_map.h"
#include "pidloc/sim/sensors.h"

namespace pidloc::sim {

struct SimulationConfig {
  std::size_t frames = 200;  // per drive
  std::uint64_t seed = 1;
  std::size_t start = 0;  // first frame of the trajectory to use
  int same_area_drives = 1;
  int cross_area_drives = 0;
  double initial_heading_deg = 0.0;  // heading of the first frame, counter-clockwise from East
  std::string date = "2026_01_01";
  GeodeticPoint origin{49.015, 8.4343, 116.4};  // the map's geodetic origin (Karlsruhe)
  cv::Size image_size{1242, 375};
  LidarConfig lidar;
  CameraConfig camera;
  GroundMapConfig ground;
  double satellite_metres_per_pixel = cross_view::metresPerPixel();
  int tile_size = cross_view::kTileSize;
  // How far from the truth a tile's centre may lie and still be cut from the drive's GeoTIFF:
  // the around-start protocol cuts tiles around starts up to +-20 m off on each axis (28.3 m
  // diagonally), so the world reaches this much further than half a tile beyond the drive.
  double start_reach_m = 30.0;
  // The terrain model written beside the orthophoto (satellite/<drive>_dem.tif): what a user's
  // DEM/DTM is, with a smooth error of its own (value noise on a 25 m lattice, 1 sigma).
  double dem_metres_per_pixel = 1.0;
  double dem_error_m = 0.1;
  double test_fraction = 0.2;  // same-area frames held out for test1 (blocks of min(50, frames/10))
};

struct SimulationSummary {
  std::size_t frames = 0;
  double seconds = 0.0;
  std::vector<std::string> drives;
};

// Writes the dataset to `out`, which must not exist or be empty. Everything is written under a
// temporary sibling folder and renamed into place at the end: an error leaves nothing behind.
// `progress(done, total)` is called after each frame.
SimulationSummary simulate(const Trajectory& camera_trajectory, const std::vector<double>& times,
                           const SimulationConfig& config, const std::filesystem::path& out,
                           const std::function<void(std::size_t, std::size_t)>& progress = {});

// The name of drive `index` (0-based): <date>_drive_<index+1, 4 digits>_sync.
std::string driveName(const SimulationConfig& config, int index);

}  // namespace pidloc::sim
