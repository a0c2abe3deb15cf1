#include "pidloc/eval/trajectory_alignment.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "pidloc/eval/trajectory_metrics.h"
#include "synthetic_trajectories.h"

namespace pidloc::eval {
namespace {
using testing::helix;
using testing::makePose;
using testing::rotationAbout;

TEST(TrajectoryAlignment, PureOffsetGivesItsNormWithoutAlignmentAndZeroWithSe3) {
  const std::vector<Pose3> gt = helix(50);
  const Eigen::Vector3d offset(3.0, -4.0, 12.0);  // norm 13
  std::vector<Pose3> est;
  for (const Pose3& p : gt) est.push_back(makePose(p.linear(), p.translation() + offset));

  const AbsolutePoseError none = absolutePoseError(gt, est, Alignment::kNone);
  EXPECT_NEAR(none.translation_m.rmse, 13.0, 1e-12);
  EXPECT_NEAR(none.translation_m.mean, 13.0, 1e-12);
  EXPECT_NEAR(none.translation_m.median, 13.0, 1e-12);
  EXPECT_NEAR(none.translation_m.max, 13.0, 1e-12);

  const AbsolutePoseError se3 = absolutePoseError(gt, est, Alignment::kSe3);
  EXPECT_NEAR(se3.translation_m.max, 0.0, 1e-9);
  EXPECT_TRUE(se3.alignment.translation.isApprox(-offset, 1e-9));
  EXPECT_DOUBLE_EQ(se3.alignment.scale, 1.0);
}

// A ground truth that never moves would be fitted by shrinking the estimate to a point (scale 0,
// APE 0, whatever the estimate): sim3 refuses it, se3 still measures.
TEST(TrajectoryAlignment, Sim3AgainstAStillGroundTruthIsRefused) {
  const std::vector<Pose3> still(40, Pose3::Identity());
  const std::vector<Pose3> moving = helix(40);
  try {
    absolutePoseError(still, moving, Alignment::kSim3);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ground truth that moves"), std::string::npos) << e.what();
  }
  EXPECT_GT(absolutePoseError(still, moving, Alignment::kSe3).translation_m.rmse, 0.1);
}

TEST(TrajectoryAlignment, RotationAboutTheFirstPoseIsUndoneBySe3) {
  const std::vector<Pose3> gt = helix(60);
  // est = T gt with T a rotation about the first position: what an odometry that starts with a
  // wrong heading produces.
  const Eigen::Matrix3d r = rotationAbout({0.3, -0.2, 1.0}, 0.7);
  const Eigen::Vector3d c = gt.front().translation();
  std::vector<Pose3> est;
  for (const Pose3& p : gt) est.push_back(makePose(r * p.linear(), c + r * (p.translation() - c)));

  EXPECT_GT(absolutePoseError(gt, est, Alignment::kNone).translation_m.rmse, 1.0);
  const AbsolutePoseError se3 = absolutePoseError(gt, est, Alignment::kSe3);
  EXPECT_NEAR(se3.translation_m.max, 0.0, 1e-9);
  EXPECT_TRUE(se3.alignment.rotation.isApprox(r.transpose(), 1e-9));
  // Orientations come back too, although only positions took part.
  for (std::size_t i = 0; i < gt.size(); ++i) {
    EXPECT_TRUE(se3.aligned_estimate[i].linear().isApprox(gt[i].linear(), 1e-9));
  }
}

TEST(TrajectoryAlignment, ScaledCopyIsUndoneBySim3AndTheScaleIsRecovered) {
  const std::vector<Pose3> gt = helix(40);
  const Eigen::Matrix3d r = rotationAbout({1.0, 2.0, 0.5}, -0.4);
  const Eigen::Vector3d t(5.0, 1.0, -2.0);
  const double est_scale = 0.25;  // a monocular estimate at a quarter of the true size
  std::vector<Pose3> est;
  for (const Pose3& p : gt) {
    est.push_back(makePose(r * p.linear(), est_scale * (r * p.translation()) + t));
  }

  EXPECT_GT(absolutePoseError(gt, est, Alignment::kSe3).translation_m.rmse, 1.0);
  const AbsolutePoseError sim3 = absolutePoseError(gt, est, Alignment::kSim3);
  EXPECT_NEAR(sim3.translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(sim3.alignment.scale, 1.0 / est_scale, 1e-9);
}

TEST(TrajectoryAlignment, NeverReturnsAReflection) {
  // A mirrored, planar point set: the best orthogonal map is a reflection, Umeyama's S keeps R
  // a rotation.
  std::vector<Eigen::Vector3d> source = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0.5, 0}};
  std::vector<Eigen::Vector3d> target;
  for (const Eigen::Vector3d& p : source) target.emplace_back(-p.x(), p.y(), p.z());
  const Similarity3 s = umeyamaAlignment(source, target, false);
  EXPECT_NEAR(s.rotation.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((s.rotation.transpose() * s.rotation).isIdentity(1e-12));
}

TEST(TrajectoryAlignment, NoneIsTheIdentity) {
  const std::vector<Pose3> gt = helix(10);
  const Similarity3 s = alignTrajectory(gt, gt, Alignment::kNone);
  EXPECT_TRUE(s.rotation.isIdentity());
  EXPECT_TRUE(s.translation.isZero());
  EXPECT_EQ(s.scale, 1.0);
}

TEST(TrajectoryAlignment, RejectsUnpairedEmptyAndSinglePointScale) {
  EXPECT_THROW(umeyamaAlignment({{0, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, false), std::invalid_argument);
  EXPECT_THROW(umeyamaAlignment({}, {}, false), std::invalid_argument);
  EXPECT_THROW(umeyamaAlignment({{1, 2, 3}, {1, 2, 3}}, {{0, 0, 0}, {1, 0, 0}}, true),
               std::invalid_argument);
  // A single pose still aligns rigidly: the translation alone.
  const Similarity3 s = umeyamaAlignment({{1, 2, 3}}, {{4, 6, 8}}, false);
  EXPECT_TRUE(s.apply(Eigen::Vector3d(1, 2, 3)).isApprox(Eigen::Vector3d(4, 6, 8)));
}

TEST(TrajectoryAlignment, NamesRoundTrip) {
  for (Alignment a : {Alignment::kNone, Alignment::kSe3, Alignment::kSim3}) {
    EXPECT_EQ(parseAlignment(alignmentName(a)), a);
  }
  EXPECT_FALSE(parseAlignment("SE3").has_value());
}

}  // namespace
}  // namespace pidloc::eval
