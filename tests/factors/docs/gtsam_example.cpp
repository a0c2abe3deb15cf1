// The GTSAM examples of docs/factors.md and gtsam/absolute_pose_factor.h, compiled wherever
// GTSAM is found (docs_test.cpp checks the printed copies everywhere), and run.

// [doc:docs/factors.md:gtsam]
#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <pidloc/gtsam/absolute_pose_factor.h>

using gtsam::symbol_shorthand::X;

// A PIDLoc fix (map-frame x, y, yaw) on X(1), and the same fix with GTSAM's Huber kernel on
// X(2) (its threshold in whitened units, as pidloc's).
void addFixes(gtsam::NonlinearFactorGraph& graph, const pidloc::Pose2& fix,
              const Eigen::Matrix3d& fix_covariance) {
  // [doc:gtsam/absolute_pose_factor.h]
  graph.emplace_shared<pidloc::GtsamAbsolutePoseFactor>(X(1), fix, fix_covariance);
  // [/doc:gtsam/absolute_pose_factor.h]
  graph.emplace_shared<pidloc::GtsamAbsolutePoseFactor>(
      X(2), fix, fix_covariance,
      gtsam::noiseModel::Robust::Create(gtsam::noiseModel::mEstimator::Huber::Create(1.345),
                                        gtsam::noiseModel::Gaussian::Covariance(fix_covariance)));
}
// [/doc:docs/factors.md:gtsam]

#include <gtest/gtest.h>
#include <gtsam/nonlinear/Values.h>

namespace {

// Both poses 10 sigma from the fix: the Gaussian factor's error is |S e|^2 / 2 = 50, the Huber
// one's far less.
TEST(DocsExamples, TheGtsamExampleAddsAGaussianAndARobustFix) {
  gtsam::NonlinearFactorGraph graph;
  addFixes(graph, pidloc::Pose2{1.0, 0.0, 0.0}, Eigen::Vector3d(0.01, 0.01, 1e-4).asDiagonal());
  ASSERT_EQ(graph.size(), 2u);
  gtsam::Values values;
  values.insert(X(1), gtsam::Pose3());
  values.insert(X(2), gtsam::Pose3());
  EXPECT_NEAR(graph.at(0)->error(values), 50.0, 1e-9);
  EXPECT_LT(graph.at(1)->error(values), 0.5 * graph.at(0)->error(values));
}

}  // namespace
