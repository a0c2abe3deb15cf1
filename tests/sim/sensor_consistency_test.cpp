// The sensors render one world: what the LiDAR hits, the camera sees at the same depth, and the
// satellite image shows from above.
#include <gtest/gtest.h>

#include "pidloc/io/kitti_calibration.h"
#include "pidloc/sim/drive_path.h"
#include "pidloc/sim/kitti_rig.h"
#include "pidloc/sim/sensors.h"
#include "pidloc/sim/world.h"
#include "sim_test_support.h"

namespace pidloc::sim {
namespace {

class SensorConsistency : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new KittiRig(kittiRig());
    // 150 frames of KITTI 00 (about 100 m of real motion), in a world of its own.
    path_ = new DrivePath(
        drivePathFromKitti(testing::kitti00(), testing::kitti00Times(), 0, 150, 0.4, *rig_));
    world_ = new World(*path_, drawWorldStyle(5), 11);
  }
  static void TearDownTestSuite() {
    delete world_;
    delete path_;
    delete rig_;
  }
  static Pose3 mapFromVelodyne(std::size_t i) {
    return path_->imu_poses[i] * rig_->imuToVelodyne().inverse();
  }

  static KittiRig* rig_;
  static DrivePath* path_;
  static World* world_;
};
KittiRig* SensorConsistency::rig_ = nullptr;
DrivePath* SensorConsistency::path_ = nullptr;
World* SensorConsistency::world_ = nullptr;

TEST(KittiRig, EmbeddedCalibrationIsTheRealOne) {
  const auto date = testing::sharedData() / "kitti_raw_sample" / "2011_09_26";
  const KittiRig rig = kittiRig();
  const CamToCamCalibration real = readCamToCamCalibration(date / "calib_cam_to_cam.txt");
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rig.cam_to_cam.cameras[i].P_rect, real.cameras[i].P_rect);
    EXPECT_EQ(rig.cam_to_cam.cameras[i].R_rect, real.cameras[i].R_rect);
  }
  EXPECT_EQ(rig.velo_to_cam.R, readRigidCalibration(date / "calib_velo_to_cam.txt").R);
  EXPECT_EQ(rig.imu_to_velo.T, readRigidCalibration(date / "calib_imu_to_velo.txt").T);
}

TEST_F(SensorConsistency, WorldHasTheRepetitiveStructuresThatTrapLocalizers) {
  const WorldStats& s = world_->stats();
  EXPECT_GT(s.buildings, 5);
  EXPECT_GT(s.trees, 5);
  EXPECT_GT(s.triangles, 10000u);
}

TEST_F(SensorConsistency, ScanLooksLikeAnHdl64) {
  LidarTruth truth;
  const PointCloud cloud = scanLidar(*world_, mapFromVelodyne(60), LidarConfig{}, 42, &truth);
  EXPECT_GT(cloud.size(), 70000u);
  EXPECT_LT(cloud.size(), 133312u);
  std::size_t ground = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_GE(cloud.reflectance[i], 0.0f);
    ASSERT_LE(cloud.reflectance[i], 1.0f);
    ASSERT_LT(cloud.points[i].norm(), 121.0f);
    ground += isGroundMaterial(truth.materials[i]) || truth.materials[i] == Material::kKerb;
  }
  // The road and the lots around it take a good share of the returns, as in KITTI.
  EXPECT_GT(ground, cloud.size() / 4);
  // The lowest beam meets flat ground about 1.73 / tan(24.8 deg) = 3.75 m away.
  float nearest = 1e9f;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (truth.materials[i] == Material::kAsphalt)
      nearest = std::min(nearest, cloud.points[i].head<2>().norm());
  }
  EXPECT_NEAR(nearest, 3.7, 0.8);
}

TEST_F(SensorConsistency, LidarPointsProjectOntoTheSurfaceTheCameraSees) {
  const std::size_t frame = 80;
  LidarTruth lidar_truth;
  const PointCloud cloud =
      scanLidar(*world_, mapFromVelodyne(frame), LidarConfig{}, 7, &lidar_truth);
  const Pose3 velo_to_camera = rig_->velodyneToCamera2();
  const Eigen::Matrix3d K = rig_->camera2Intrinsics();
  CameraTruth camera_truth;
  const cv::Size size(1242, 375);
  renderCamera(*world_, mapFromVelodyne(frame) * velo_to_camera.inverse(), K, size, CameraConfig{},
               7, &camera_truth);
  std::size_t inside = 0, agree = 0, same_material = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // The noise-free point: the true range along the ray.
    const Eigen::Vector3d p =
        (cloud.points[i].cast<double>().normalized() * lidar_truth.true_ranges[i]);
    const Eigen::Vector3d x = velo_to_camera * p;
    if (x.z() < 1.0) continue;
    const Eigen::Vector3d uv = K * x;
    const int u = int(std::lround(uv.x() / uv.z())), v = int(std::lround(uv.y() / uv.z()));
    if (u < 0 || v < 0 || u >= size.width || v >= size.height) continue;
    ++inside;
    const float depth = camera_truth.depth.at<float>(v, u);
    // Within 2 % of the depth (a pixel's footprint), away from occlusion edges.
    agree += std::abs(depth - x.z()) < 0.05 + 0.02 * x.z();
    same_material +=
        camera_truth.material.at<uchar>(v, u) == static_cast<uchar>(lidar_truth.materials[i]);
  }
  ASSERT_GT(inside, 10000u);
  EXPECT_GT(double(agree) / inside, 0.95);
  EXPECT_GT(double(same_material) / inside, 0.85);
}

TEST_F(SensorConsistency, GroundPointsLandOnTheSameMaterialInTheSatelliteImage) {
  const std::size_t frame = 100;
  LidarTruth truth;
  const PointCloud cloud = scanLidar(*world_, mapFromVelodyne(frame), LidarConfig{}, 9, &truth);
  const double mpp = 0.19583;
  const Eigen::Vector2d centre = path_->imu_poses[frame].translation().head<2>();
  const int size = 512;
  const Eigen::Vector2d top_left = centre + Eigen::Vector2d(-size / 2 * mpp, size / 2 * mpp);
  cv::Mat material;
  const cv::Mat image = renderSatellite(*world_, top_left, size, size, mpp, &material);
  ASSERT_EQ(image.size(), cv::Size(size, size));
  std::size_t ground = 0, agree = 0;
  const Pose3 map_from_velo = mapFromVelodyne(frame);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Material m = truth.materials[i];
    if (!isGroundMaterial(m) || m == Material::kLaneMarking) continue;
    const Eigen::Vector3d x = map_from_velo * cloud.points[i].cast<double>();
    const int u = int((x.x() - top_left.x()) / mpp), v = int((top_left.y() - x.y()) / mpp);
    if (u < 0 || v < 0 || u >= size || v >= size) continue;
    const Material seen = static_cast<Material>(material.at<uchar>(v, u));
    if (seen == Material::kFoliage) continue;  // a canopy hides the ground from above, as it should
    ++ground;
    agree += seen == m;
  }
  ASSERT_GT(ground, 5000u);
  // The satellite is misregistered by a few decimetres, so boundaries may differ; regions agree.
  EXPECT_GT(double(agree) / ground, 0.9);
}

TEST_F(SensorConsistency, SameKeySameScanOtherKeyOtherNoise) {
  const PointCloud a = scanLidar(*world_, mapFromVelodyne(20), LidarConfig{}, 3);
  const PointCloud b = scanLidar(*world_, mapFromVelodyne(20), LidarConfig{}, 3);
  const PointCloud c = scanLidar(*world_, mapFromVelodyne(20), LidarConfig{}, 4);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); i += 97) EXPECT_EQ(a.points[i], b.points[i]);
  EXPECT_NE(a.size() == c.size() && a.points[100] == c.points[100], true);
}

}  // namespace
}  // namespace pidloc::sim
