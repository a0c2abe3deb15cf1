#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/text.h"
#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::rawDate;
using testing::ScratchDir;

TEST(RigidCalibration, ReadsTheRealVeloToCam) {
  const RigidCalibration c = readRigidCalibration(rawDate() / "calib_velo_to_cam.txt");
  Eigen::Matrix3d r;
  r << 7.533745e-03, -9.999714e-01, -6.166020e-04, 1.480249e-02, 7.280733e-04, -9.998902e-01,
      9.998621e-01, 7.523790e-03, 1.480755e-02;
  EXPECT_EQ(c.R, r);
  EXPECT_EQ(c.T, Eigen::Vector3d(-4.069766e-03, -7.631618e-02, -2.717806e-01));
  // The LiDAR's forward axis is the camera's z (forward) axis.
  EXPECT_GT((c.transform().linear() * Eigen::Vector3d::UnitX()).z(), 0.999);
}

TEST(RigidCalibration, ReadsTheRealImuToVelo) {
  const RigidCalibration c = readRigidCalibration(rawDate() / "calib_imu_to_velo.txt");
  EXPECT_EQ(c.T, Eigen::Vector3d(-8.086759e-01, 3.195559e-01, -7.997231e-01));
  EXPECT_NEAR(c.R(0, 0), 9.999976e-01, 0);
}

TEST(CamToCam, ReadsAllFourCamerasOfTheRealFile) {
  const CamToCamCalibration c = readCamToCamCalibration(rawDate() / "calib_cam_to_cam.txt");
  EXPECT_EQ(c.cameras[2].P_rect(0, 0), 7.215377e+02);
  EXPECT_EQ(c.cameras[2].P_rect(0, 3), 4.485728e+01);
  EXPECT_EQ(c.cameras[2].rectified_size, Eigen::Vector2d(1242, 375));
  EXPECT_EQ(c.cameras[1].T.x(), -5.370000e-01);
  EXPECT_EQ(c.cameras[0].size, Eigen::Vector2d(1392, 512));
}

TEST(CamToCam, ProjectsAPointAheadIntoTheImage) {
  const CamToCamCalibration cam = readCamToCamCalibration(rawDate() / "calib_cam_to_cam.txt");
  const RigidCalibration velo = readRigidCalibration(rawDate() / "calib_velo_to_cam.txt");
  const Eigen::Matrix<double, 3, 4> p = velodyneToImageProjection(cam, velo, 2);
  const Eigen::Vector3d x = p * Eigen::Vector4d(20.0, 0.0, 0.0, 1.0);
  const Eigen::Vector2d uv = x.head<2>() / x.z();
  // 20 m straight ahead lands near the principal point (609.6, 172.9), a little off because
  // the LiDAR sits above and behind the camera.
  EXPECT_NEAR(uv.x(), 609.6, 15.0);
  EXPECT_NEAR(uv.y(), 172.9, 40.0);
  EXPECT_GT(x.z(), 19.0);
}

TEST(Calibration, MissingKeyNamesFileAndKey) {
  ScratchDir dir;
  testing::writeText(dir / "calib_velo_to_cam.txt", "calib_time: x\nR: 1 0 0 0 1 0 0 0 1\n");
  expectDataError([&] { readRigidCalibration(dir / "calib_velo_to_cam.txt"); },
                  {"calib_velo_to_cam.txt", "key 'T'", "no such key"});
  // A damaged copy of the real cam_to_cam without P_rect_02.
  std::string text = readTextFile(rawDate() / "calib_cam_to_cam.txt");
  const std::size_t at = text.find("P_rect_02");
  text.erase(at, text.find('\n', at) - at + 1);
  testing::writeText(dir / "calib_cam_to_cam.txt", text);
  expectDataError([&] { readCamToCamCalibration(dir / "calib_cam_to_cam.txt"); },
                  {"calib_cam_to_cam.txt", "P_rect_02"});
}

TEST(Calibration, WrongCountsAndBadLinesAreErrors) {
  expectDataError([] { parseRigidCalibration("R: 1 0 0 0 1 0 0 0 1\nT: 1 2\n", "c.txt"); },
                  {"line 2", "key 'T'", "3 numbers", "2"});
  expectDataError([] { parseRigidCalibration("R: 1 0 0 0 1 0 0 0 2\nT: 1 2 3\n", "c.txt"); },
                  {"key 'R'", "orthonormal"});
  expectDataError([] { parseRigidCalibration("no colon here\n", "c.txt"); },
                  {"line 1", "key: values"});
  expectDataError([] { parseRigidCalibration("", "c.txt"); }, {"empty"});
}

TEST(Calibration, ProjectionWithoutFocalLengthIsAnError) {
  std::string text = readTextFile(rawDate() / "calib_cam_to_cam.txt");
  const std::size_t at = text.find("P_rect_02: ") + std::string("P_rect_02: ").size();
  text.replace(at, std::string("7.215377e+02").size(), "0.000000e+00");
  expectDataError([&] { parseCamToCamCalibration(text, "cc.txt"); },
                  {"cc.txt", "key 'P_rect_02'", "fx, fy > 0"});
}

// S_rect_02 becomes the camera's cv::Size (kitti_sequences.cpp): a size no int holds made that
// conversion undefined; a fraction or nothing is no image size either.
TEST(Calibration, RectifiedImageSizeMustBeWholePixels) {
  const std::string real = readTextFile(rawDate() / "calib_cam_to_cam.txt");
  const std::size_t at = real.find("S_rect_02: ") + std::string("S_rect_02: ").size();
  const std::size_t end = real.find('\n', at);
  for (const char* size : {"1.000000e+300 3.750000e+02", "1.242000e+03 0.000000e+00",
                           "1.242500e+03 3.750000e+02", "-1.242000e+03 3.750000e+02"}) {
    std::string text = real;
    text.replace(at, end - at, size);
    expectDataError([&] { parseCamToCamCalibration(text, "cc.txt"); },
                    {"cc.txt", "key 'S_rect_02'", "whole numbers of pixels"});
  }
}

TEST(Calibration, WritersRoundTrip) {
  ScratchDir dir;
  const CamToCamCalibration cam = readCamToCamCalibration(rawDate() / "calib_cam_to_cam.txt");
  writeCamToCamCalibration(dir / "cc.txt", cam);
  const CamToCamCalibration back = readCamToCamCalibration(dir / "cc.txt");
  for (int i = 0; i < 4; ++i)
    EXPECT_LT((back.cameras[i].P_rect - cam.cameras[i].P_rect).norm(), 1e-3);

  OdometryCalibration odo;
  for (int i = 0; i < 4; ++i) odo.P[i] = cam.cameras[i].P_rect;
  odo.velo_to_cam = readRigidCalibration(rawDate() / "calib_velo_to_cam.txt").transform();
  writeOdometryCalibration(dir / "calib.txt", odo);
  const OdometryCalibration odo_back = readOdometryCalibration(dir / "calib.txt");
  EXPECT_LT((odo_back.velo_to_cam.matrix() - odo.velo_to_cam.matrix()).norm(), 1e-5);
  EXPECT_LT((odo_back.P[2] - odo.P[2]).norm(), 1e-3);
}

}  // namespace
}  // namespace pidloc
