#pragma once
// A tiny cross-view KITTI layout on disk, written with io's writers.
#include <fmt/format.h>

#include <filesystem>

#include "pidloc/io/cross_view.h"
#include "pidloc/io/image.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/point_cloud.h"
#include "pidloc/io/satellite_map.h"
#include "tests/pidloc/tiny.h"
#include "tests/support/scratch_dir.h"

namespace pidloc::testing {
namespace fs = std::filesystem;

// A cross-view layout of `frames` frames (two unless asked): 64x32 camera, 64x64 tile, velodyne =
// IMU frame; every frame in train_files.txt, the first in test2_files.txt with a perturbation. Both
// frames sit at the map origin; the drive's GeoTIFF (satellite/<drive>.tif, 0.5 m per pixel, 100 m
// square around the origin) is what the around-start protocol cuts its tiles from.
struct MiniLayout {
  ScratchDir scratch;
  fs::path root;
  SplitEntry entry{"2026_01_01", "2026_01_01_drive_0001_sync", "0000000000", 0.5, -0.25, 0.1};

  GeodeticPoint origin{49.015, 8.43, 0.0};
  fs::path mapPath() const { return root / "satellite" / (entry.drive + ".tif"); }

  explicit MiniLayout(const std::string& name, cv::Size image_size = {64, 32},
                      std::vector<Eigen::Vector3f> velo_points = {}, int frames = 2) {
    root = scratch / ("frames_" + name);  // not there yet: the writers make it
    const fs::path date = root / "raw_data" / entry.date, drive = date / entry.drive;
    CamToCamCalibration cam;
    for (CameraCalibration& c : cam.cameras) {
      c.size = c.rectified_size = Eigen::Vector2d(64, 32);
      c.P_rect.leftCols<3>() = tinyK();
    }
    writeCamToCamCalibration(date / "calib_cam_to_cam.txt", cam);
    RigidCalibration velo;  // x_cam = -y, y_cam = -z, z_cam = x
    velo.R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    writeRigidCalibration(date / "calib_velo_to_cam.txt", velo);
    writeRigidCalibration(date / "calib_imu_to_velo.txt", RigidCalibration{});
    const bool given = !velo_points.empty();
    std::vector<SplitEntry> train;
    for (int k = 0; k < frames; ++k) {
      const std::string frame = fmt::format("{:010d}", k);
      writeImage(drive / "image_02" / "data" / (frame + ".png"),
                 randomImage(image_size.width, image_size.height, 1 + 10 * k));
      writeImage(root / "satmap" / entry.date / entry.drive / (frame + ".png"),
                 randomImage(64, 64, 2 + 10 * k));
      if (!given) {
        velo_points.clear();
        for (const Eigen::Vector3f& p : viewPoints(40, 3 + 10 * k))
          velo_points.emplace_back(p.z(), -p.x(), -p.y());
      }
      PointCloud cloud;
      cloud.points = velo_points;
      cloud.reflectance.assign(velo_points.size(), 0.5f);
      writeVelodyneScan(drive / "velodyne_points" / "data" / (frame + ".bin"), cloud);
      OxtsPacket oxts;
      oxts.lat = 49.015;
      oxts.lon = 8.43;
      oxts.yaw = 0.7 - 0.2 * k;
      writeOxtsPacket(drive / "oxts" / "data" / (frame + ".txt"), oxts);
      train.push_back(SplitEntry{entry.date, entry.drive, frame, {}, {}, {}});
    }
    SatelliteMap::write(mapPath(), randomImage(200, 200, 99), origin, 0.5, {-50.0, 50.0});
    writeSplitFile(root / "train_files.txt", train);
    writeSplitFile(root / "test2_files.txt", {entry});
  }
};

}  // namespace pidloc::testing
