// The g2o example of docs/factors.md, compiled as it is printed there (docs_test.cpp checks the
// printed copy against the marked region), and run.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/scratch_dir.h"

// [doc:docs/factors.md:g2o]
#include <pidloc/backend/g2o_reader.h>
#include <pidloc/backend/g2o_writer.h>

// Two poses joined by odometry, the first held fixed, a PIDLoc fix on the second: written to
// `path` as g2o, and read back.
pidloc::PoseGraph writeAndReadBack(const pidloc::Pose3& odometry,
                                   const pidloc::Matrix6d& odometry_covariance,
                                   const pidloc::Pose2& fix, const Eigen::Matrix3d& fix_covariance,
                                   const std::string& path) {
  pidloc::PoseGraph graph;  // backend/pose_graph.h
  graph.poses[0] = pidloc::Pose3::Identity();
  graph.poses[1] = odometry;  // the initial guess
  graph.fixed.insert(0);      // FIX 0: the gauge, where a graph has no prior
  graph.relatives.push_back({0, 1, odometry, odometry_covariance});
  graph.absolutes.push_back({1, fix, fix_covariance});
  pidloc::writeG2o(graph, path);
  return pidloc::readG2o(path);
}
// [/doc:docs/factors.md:g2o]

namespace pidloc {
namespace {

TEST(DocsExamples, TheG2oExampleWritesTheFixedVertexAndReadsItBack) {
  const testing::ScratchDir scratch;
  const std::string path = (scratch.path() / "graph.g2o").string();
  const Pose3 odometry = toPose3({10.0, 0.0, 0.1});
  const Matrix6d odometry_covariance = Matrix6d::Identity() * 0.01;
  const PoseGraph back = writeAndReadBack(odometry, odometry_covariance, {10.2, 0.5, 0.1},
                                          Eigen::Vector3d(2.25, 2.25, 7e-4).asDiagonal(), path);
  EXPECT_EQ(back.fixed, std::set<Key>{0});
  ASSERT_EQ(back.poses.size(), 2u);
  EXPECT_TRUE(back.poses.at(1).isApprox(odometry, 1e-12));
  ASSERT_EQ(back.relatives.size(), 1u);
  EXPECT_TRUE(back.relatives[0].covariance.isApprox(odometry_covariance, 1e-9));
  ASSERT_EQ(back.absolutes.size(), 1u);
  EXPECT_NEAR(back.absolutes[0].measured.y, 0.5, 1e-12);
  EXPECT_TRUE(back.priors.empty());
}

}  // namespace
}  // namespace pidloc
