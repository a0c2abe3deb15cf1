#pragma once
// The calibration files of KITTI raw drives (calib_cam_to_cam.txt, calib_velo_to_cam.txt,
// calib_imu_to_velo.txt) and of KITTI odometry sequences (calib.txt), read and written.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>

#include "pidloc/geometry/pose.h"

namespace pidloc {

// One camera of calib_cam_to_cam.txt: the unrectified model (S, K, D, R, T to camera 0) and
// the rectified one (S_rect, R_rect, P_rect).
struct CameraCalibration {
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  // S_xx: width, height before rectification
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 5, 1> D = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  Eigen::Vector2d rectified_size = Eigen::Vector2d::Zero();  // S_rect_xx
  Eigen::Matrix3d R_rect = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P_rect = Eigen::Matrix<double, 3, 4>::Zero();
};

struct CamToCamCalibration {
  std::array<CameraCalibration, 4> cameras;  // 00, 01 grey; 02, 03 colour
};

// A rigid transform file (R: 9 numbers row-major, T: 3 numbers), e.g. velo -> cam 0.
struct RigidCalibration {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  Pose3 transform() const;  // x_to = R x_from + T
};

// calib.txt of an odometry sequence: P0..P3 (3x4) and Tr (velodyne -> camera 0, 3x4).
struct OdometryCalibration {
  std::array<Eigen::Matrix<double, 3, 4>, 4> P;
  Pose3 velo_to_cam = Pose3::Identity();
};

CamToCamCalibration parseCamToCamCalibration(std::string_view text, const std::string& source);
RigidCalibration parseRigidCalibration(std::string_view text, const std::string& source);
OdometryCalibration parseOdometryCalibration(std::string_view text, const std::string& source);

CamToCamCalibration readCamToCamCalibration(const std::filesystem::path& path);
RigidCalibration readRigidCalibration(const std::filesystem::path& path);
OdometryCalibration readOdometryCalibration(const std::filesystem::path& path);

// Writers produce files that the readers above (and KITTI's devkit) read back unchanged.
void writeCamToCamCalibration(const std::filesystem::path& path, const CamToCamCalibration& c);
void writeRigidCalibration(const std::filesystem::path& path, const RigidCalibration& c);
void writeOdometryCalibration(const std::filesystem::path& path, const OdometryCalibration& c);

// The transform from the velodyne to the rectified frame of camera `camera`, and the 3x4
// projection of velodyne points into that camera's rectified image:
// x_img ~ P_rect_xx * R_rect_00 * T_velo_to_cam * x_velo (KITTI's raw devkit).
Eigen::Matrix<double, 3, 4> velodyneToImageProjection(const CamToCamCalibration& cam,
                                                      const RigidCalibration& velo_to_cam,
                                                      int camera);

// A rectified projection P = K [I | t] split into K and the camera's offset t from camera 0.
void splitRectifiedProjection(const Eigen::Matrix<double, 3, 4>& p, Eigen::Matrix3d* k,
                              Eigen::Vector3d* t);
// x_cam_rect = T * x_velo for the rectified frame of `camera` (x right, y down, z forward):
// the baseline to camera 0, R_rect_00 and the velodyne-to-camera-0 transform.
Pose3 velodyneToRectifiedCamera(const CamToCamCalibration& cam, const RigidCalibration& velo_to_cam,
                                int camera);

}  // namespace pidloc
