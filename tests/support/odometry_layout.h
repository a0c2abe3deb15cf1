#pragma once
// KITTI odometry sequences made from raw drives, for the tests that read that layout:
// calib.txt as the odometry benchmark writes it (P0..P3 rectified, Tr velodyne -> rectified
// camera 0) from a raw date folder's calibration, and a whole sequence linking a raw drive's
// scans and images.

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/sequence.h"

namespace pidloc::testing {

inline void writeOdometryCalibrationOf(const std::filesystem::path& raw_date,
                                       const std::filesystem::path& calib_txt) {
  const CamToCamCalibration cam = readCamToCamCalibration(raw_date / "calib_cam_to_cam.txt");
  const RigidCalibration velo = readRigidCalibration(raw_date / "calib_velo_to_cam.txt");
  OdometryCalibration calibration;
  for (int i = 0; i < 4; ++i) calibration.P[i] = cam.cameras[i].P_rect;
  Pose3 rectify = Pose3::Identity();
  rectify.linear() = cam.cameras[0].R_rect;
  calibration.velo_to_cam = rectify * velo.transform();
  writeOdometryCalibration(calib_txt, calibration);
}

// `folder`/sequences/00 from `raw_drive`: its scans and camera-2 images linked, its scan times,
// calib.txt from its date, and, when `with_imu_calibration`, the date's calib_imu_to_velo.txt
// beside calib.txt. No poses and no OXTS: the layout as the odometry benchmark ships it.
inline std::filesystem::path odometrySequenceOf(const std::filesystem::path& raw_drive,
                                                const std::filesystem::path& folder,
                                                bool with_imu_calibration) {
  namespace fs = std::filesystem;
  const auto raw = Sequence::open(raw_drive);
  const fs::path sequence = folder / "sequences" / "00";
  fs::create_directories(sequence / "velodyne");
  fs::create_directories(sequence / "image_2");
  std::ofstream times(sequence / "times.txt");
  for (std::size_t i = 0; i < raw->size(); ++i) {
    const std::string name = fmt::format("{:06d}", i);
    fs::create_symlink(raw->scanPath(i), sequence / "velodyne" / (name + ".bin"));
    fs::create_symlink(raw_drive / "image_02" / "data" / fmt::format("{:010d}.png", i),
                       sequence / "image_2" / (name + ".png"));
    times << fmt::format("{:.9f}\n", raw->time(i) - raw->time(0));
  }
  writeOdometryCalibrationOf(raw_drive.parent_path(), sequence / "calib.txt");
  if (with_imu_calibration) {
    fs::copy_file(raw_drive.parent_path() / "calib_imu_to_velo.txt",
                  sequence / "calib_imu_to_velo.txt");
  }
  return sequence;
}

}  // namespace pidloc::testing
