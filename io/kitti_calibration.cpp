#include "pidloc/io/kitti_calibration.h"

#include <fmt/format.h>

#include <cmath>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/key_value_file.h"
#include "pidloc/io/text.h"

namespace pidloc {
namespace {
constexpr double kRotationTolerance = 1e-3;

Eigen::Matrix3d checkedRotation(const KeyValueFile& file, const std::string& key) {
  const Eigen::Matrix3d r = file.matrix<3, 3>(key);
  if (!isRotation(r, kRotationTolerance)) {
    throw DataError(file.source(), "key '" + key + "'",
                    "an orthonormal rotation with determinant +1",
                    fmt::format("det = {:.6g}", r.determinant()));
  }
  return r;
}

// A rectified projection P = K [I | t] as KITTI writes it: fx, fy > 0 and a last row 0 0 1 t_z.
Eigen::Matrix<double, 3, 4> checkedProjection(const KeyValueFile& file, const std::string& key) {
  const Eigen::Matrix<double, 3, 4> p = file.matrix<3, 4>(key);
  if (!(p(0, 0) > 0.0) || !(p(1, 1) > 0.0) || p(1, 0) != 0.0 || p(2, 0) != 0.0 || p(2, 1) != 0.0 ||
      p(2, 2) != 1.0) {
    throw DataError(file.source(), "key '" + key + "'",
                    "a projection [fx 0 cx tx; 0 fy cy ty; 0 0 1 tz] with fx, fy > 0",
                    fmt::format("fx = {}, fy = {}, last row {} {} {}", p(0, 0), p(1, 1), p(2, 0),
                                p(2, 1), p(2, 2)));
  }
  return p;
}

// A rectified image size (S_rect_xx), which becomes a cv::Size: whole pixel counts that an int
// holds (1e300 did not, and the conversion was undefined).
Eigen::Vector2d checkedImageSize(const KeyValueFile& file, const std::string& key) {
  constexpr double kMaxSide = 100000.0;
  const Eigen::Vector2d size = file.matrix<2, 1>(key);
  for (const double side : {size.x(), size.y()}) {
    if (!(side >= 1.0 && side <= kMaxSide) || side != std::floor(side)) {
      throw DataError(file.source(), "key '" + key + "'",
                      fmt::format("an image size: two whole numbers of pixels, 1 to {}", kMaxSide),
                      fmt::format("{} {}", size.x(), size.y()));
    }
  }
  return size;
}

std::string cameraKey(const char* prefix, int camera) {
  return fmt::format("{}_{:02d}", prefix, camera);
}

template <typename Matrix>
std::string joinRowMajor(const Matrix& m) {
  std::string out;
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c)
      out += fmt::format("{}{:.6e}", out.empty() ? "" : " ", m(r, c));
  return out;
}

Eigen::Matrix<double, 3, 4> toMatrix34(const Pose3& pose) {
  return pose.matrix().topRows<3>();
}
}  // namespace

Pose3 RigidCalibration::transform() const {
  Pose3 pose = Pose3::Identity();
  pose.linear() = nearestRotation(R);
  pose.translation() = T;
  return pose;
}

CamToCamCalibration parseCamToCamCalibration(std::string_view text, const std::string& source) {
  const KeyValueFile file = KeyValueFile::parse(text, source);
  CamToCamCalibration calibration;
  for (int i = 0; i < 4; ++i) {
    CameraCalibration& cam = calibration.cameras[i];
    cam.size = file.matrix<2, 1>(cameraKey("S", i));
    cam.K = file.matrix<3, 3>(cameraKey("K", i));
    cam.D = file.matrix<5, 1>(cameraKey("D", i));
    cam.R = checkedRotation(file, cameraKey("R", i));
    cam.T = file.matrix<3, 1>(cameraKey("T", i));
    cam.rectified_size = checkedImageSize(file, cameraKey("S_rect", i));
    cam.R_rect = checkedRotation(file, cameraKey("R_rect", i));
    cam.P_rect = checkedProjection(file, cameraKey("P_rect", i));
  }
  return calibration;
}

RigidCalibration parseRigidCalibration(std::string_view text, const std::string& source) {
  const KeyValueFile file = KeyValueFile::parse(text, source);
  RigidCalibration calibration;
  calibration.R = checkedRotation(file, "R");
  calibration.T = file.matrix<3, 1>("T");
  return calibration;
}

OdometryCalibration parseOdometryCalibration(std::string_view text, const std::string& source) {
  const KeyValueFile file = KeyValueFile::parse(text, source);
  OdometryCalibration calibration;
  for (int i = 0; i < 4; ++i) calibration.P[i] = checkedProjection(file, fmt::format("P{}", i));
  const Eigen::Matrix<double, 3, 4> tr = file.matrix<3, 4>("Tr");
  const Eigen::Matrix3d r = tr.leftCols<3>();
  if (!isRotation(r, kRotationTolerance)) {
    throw DataError(source, "key 'Tr'", "a 3x4 [R|t] with R orthonormal",
                    fmt::format("det R = {:.6g}", r.determinant()));
  }
  calibration.velo_to_cam.linear() = nearestRotation(r);
  calibration.velo_to_cam.translation() = tr.col(3);
  return calibration;
}

CamToCamCalibration readCamToCamCalibration(const std::filesystem::path& path) {
  return parseCamToCamCalibration(readTextFile(path), path.string());
}
RigidCalibration readRigidCalibration(const std::filesystem::path& path) {
  return parseRigidCalibration(readTextFile(path), path.string());
}
OdometryCalibration readOdometryCalibration(const std::filesystem::path& path) {
  return parseOdometryCalibration(readTextFile(path), path.string());
}

void writeCamToCamCalibration(const std::filesystem::path& path, const CamToCamCalibration& c) {
  std::string out = "calib_time: 01-Jan-2026 00:00:00\ncorner_dist: 9.950000e-02\n";
  for (int i = 0; i < 4; ++i) {
    const CameraCalibration& cam = c.cameras[i];
    out += fmt::format("{}: {}\n", cameraKey("S", i), joinRowMajor(cam.size.transpose()));
    out += fmt::format("{}: {}\n", cameraKey("K", i), joinRowMajor(cam.K));
    out += fmt::format("{}: {}\n", cameraKey("D", i), joinRowMajor(cam.D.transpose()));
    out += fmt::format("{}: {}\n", cameraKey("R", i), joinRowMajor(cam.R));
    out += fmt::format("{}: {}\n", cameraKey("T", i), joinRowMajor(cam.T.transpose()));
    out += fmt::format("{}: {}\n", cameraKey("S_rect", i),
                       joinRowMajor(cam.rectified_size.transpose()));
    out += fmt::format("{}: {}\n", cameraKey("R_rect", i), joinRowMajor(cam.R_rect));
    out += fmt::format("{}: {}\n", cameraKey("P_rect", i), joinRowMajor(cam.P_rect));
  }
  writeFileAtomically(path, out);
}

void writeRigidCalibration(const std::filesystem::path& path, const RigidCalibration& c) {
  writeFileAtomically(path, fmt::format("calib_time: 01-Jan-2026 00:00:00\nR: {}\nT: {}\n",
                                        joinRowMajor(c.R), joinRowMajor(c.T.transpose())));
}

void writeOdometryCalibration(const std::filesystem::path& path, const OdometryCalibration& c) {
  std::string out;
  for (int i = 0; i < 4; ++i) out += fmt::format("P{}: {}\n", i, joinRowMajor(c.P[i]));
  out += fmt::format("Tr: {}\n", joinRowMajor(toMatrix34(c.velo_to_cam)));
  writeFileAtomically(path, out);
}

void splitRectifiedProjection(const Eigen::Matrix<double, 3, 4>& p, Eigen::Matrix3d* k,
                              Eigen::Vector3d* t) {
  *k = p.leftCols<3>();
  if (!((*k)(0, 0) > 0.0) || !((*k)(1, 1) > 0.0) || (*k)(2, 2) != 1.0 || (*k)(1, 0) != 0.0 ||
      (*k)(2, 0) != 0.0 || (*k)(2, 1) != 0.0) {
    throw std::invalid_argument(
        "a rectified projection needs K = [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  }
  *t = k->inverse() * p.col(3);
}

Pose3 velodyneToRectifiedCamera(const CamToCamCalibration& cam, const RigidCalibration& velo_to_cam,
                                int camera) {
  if (camera < 0 || camera > 3) {
    throw std::invalid_argument(fmt::format("camera index {} outside 0..3", camera));
  }
  Eigen::Matrix3d k;
  Eigen::Vector3d offset;
  splitRectifiedProjection(cam.cameras[camera].P_rect, &k, &offset);
  Pose3 rect = Pose3::Identity();
  rect.linear() = nearestRotation(cam.cameras[0].R_rect);
  return Eigen::Translation3d(offset) * rect * velo_to_cam.transform();
}

Eigen::Matrix<double, 3, 4> velodyneToImageProjection(const CamToCamCalibration& cam,
                                                      const RigidCalibration& velo_to_cam,
                                                      int camera) {
  const Eigen::Matrix3d k = cam.cameras[camera < 0 || camera > 3 ? 0 : camera].P_rect.leftCols<3>();
  return k * velodyneToRectifiedCamera(cam, velo_to_cam, camera).matrix().topRows<3>();
}

}  // namespace pidloc
