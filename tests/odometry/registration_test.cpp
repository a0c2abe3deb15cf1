// Registration of a real scan against a rigidly moved copy of itself.
#include "pidloc/frontend/odometry/registration.h"

#include <gtest/gtest.h>

#include "pidloc/frontend/odometry/preprocessing.h"
#include "tests/odometry/test_support.h"

namespace pidloc::odometry {
namespace {
using testing::knownMotion;
using testing::realScans;
using testing::rotationErrorDeg;
using testing::toDouble;
using testing::transformed;

struct Problem {
  VoxelHashMap map{1.0, 100.0, 20};
  std::vector<Eigen::Vector3d> source;
};

// The map from the scan (0.5 m sampling); the source from the copy seen after `motion`
// (1.5 m sampling of its own 0.5 m sampling): different points of the same surfaces.
Problem makeProblem(const Pose3& motion) {
  Problem problem;
  std::vector<Eigen::Vector3d> scan = toDouble(realScans()[2]);
  cropRange(&scan, nullptr, 5.0, 100.0);
  problem.map.addPoints(voxelDownsample(scan, 0.5));
  problem.source = voxelDownsample(voxelDownsample(transformed(scan, motion.inverse()), 0.5), 1.5);
  return problem;
}

TEST(Registration, RecoversAKnownRigidTransformOfARealScan) {
  const Pose3 motion = knownMotion();
  const Problem problem = makeProblem(motion);
  const RegistrationResult result =
      Registration().align(problem.source, problem.map, Pose3::Identity(), 6.0, 2.0 / 3.0);
  ASSERT_TRUE(result.converged);
  const double translation_error = (result.pose.translation() - motion.translation()).norm();
  const double rotation_error = rotationErrorDeg(result.pose, motion);
  std::printf("error %.4f m %.4f deg, %d iterations, %zu correspondences\n", translation_error,
              rotation_error, result.iterations, result.correspondences);
  EXPECT_LT(translation_error, 0.02);
  EXPECT_LT(rotation_error, 0.1);
  EXPECT_LT((result.hessian - result.hessian.transpose()).norm(), 1e-9 * result.hessian.norm());
}

// The sums are split and joined in one fixed pattern: the same bytes for any number of threads
// and on every run, not merely equal to rounding.
TEST(Registration, EveryThreadCountGivesTheSameBytes) {
  const Problem problem = makeProblem(knownMotion());
  const auto align = [&](int threads) {
    RegistrationConfig config;
    config.max_threads = threads;
    return Registration(config).align(problem.source, problem.map, Pose3::Identity(), 6.0,
                                      2.0 / 3.0);
  };
  const RegistrationResult serial = align(1);
  ASSERT_GT(problem.source.size(), 4u * 512u);  // several chunks to split
  for (int threads : {2, 3, 0, 2}) {
    const RegistrationResult other = align(threads);
    EXPECT_EQ(serial.correspondences, other.correspondences) << threads;
    EXPECT_EQ(serial.iterations, other.iterations) << threads;
    EXPECT_TRUE((serial.pose.matrix().array() == other.pose.matrix().array()).all()) << threads;
    EXPECT_TRUE((serial.hessian.array() == other.hessian.array()).all()) << threads;
  }
}

TEST(Registration, EmptyInputsReturnTheGuess) {
  Pose3 guess = Pose3::Identity();
  guess.translation() = Eigen::Vector3d(1, 2, 3);
  VoxelHashMap map(1.0, 100.0, 20);
  const RegistrationResult result = Registration().align({{1, 1, 1}}, map, guess, 1.0, 0.3);
  EXPECT_FALSE(result.converged);
  EXPECT_EQ(result.correspondences, 0u);
  EXPECT_TRUE(result.pose.isApprox(guess));
}

}  // namespace
}  // namespace pidloc::odometry
