#include "pidloc/backend/g2o_writer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {

PoseGraph smallGraph() {
  PoseGraph g;
  g.poses[0] = Pose3::Identity();
  g.poses[1] = toPose3({1.0, 0.0, 0.1});
  g.relatives.push_back(
      {0, 1, toPose3({1.0, 0.0, 0.1}),
       (Vector6d() << 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4).finished().asDiagonal()});
  g.priors.push_back({0, Pose3::Identity(), Matrix6d::Identity() * 0.5});
  g.absolutes.push_back({1, {1.1, 0.1, 0.1}, Eigen::Vector3d(2.25, 2.25, 4e-4).asDiagonal()});
  return g;
}

std::vector<std::string> tokens(const std::string& text, const std::string& tag) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(tag + " ", 0) == 0) {
      std::istringstream words(line);
      std::vector<std::string> out;
      for (std::string w; words >> w;) out.push_back(w);
      return out;
    }
  }
  return {};
}

TEST(G2oWriter, WritesVerticesEdgesAndPriorsInG2oConventions) {
  const std::string text = toG2oString(smallGraph());
  const auto vertex = tokens(text, "VERTEX_SE3:QUAT");
  ASSERT_EQ(vertex.size(), 9u);
  EXPECT_EQ(std::stod(vertex[8]), 1.0);  // qw of the identity
  const auto edge = tokens(text, "EDGE_SE3:QUAT");
  ASSERT_EQ(edge.size(), 1u + 2u + 7u + 21u);
  // Upper triangle, row-major: I(0,0) first; I(3,3) is index 15 of the 21. Translation info is
  // rotated into the measurement frame (diagonal stays 100); rotation info is 4x (g2o's error is
  // the quaternion vector part, half the angle).
  EXPECT_NEAR(std::stod(edge[10]), 100.0, 1e-9);
  EXPECT_NEAR(std::stod(edge[10 + 15]), 4.0e4, 1e-6);
  EXPECT_NE(text.find("PARAMS_SE3OFFSET 0"), std::string::npos);
  const auto prior = tokens(text, "EDGE_SE3_PRIOR");
  ASSERT_EQ(prior.size(), 1u + 2u + 7u + 21u);
  // The fix is the second EDGE_SE3_PRIOR: at (1.1, 0.1) with the vertex's height, rotated by
  // its yaw only, and information on x, y and qz alone (qz: 4x, half the yaw angle).
  const std::string rest = text.substr(text.find("EDGE_SE3_PRIOR") + 1);
  const auto fix = tokens(rest.substr(rest.find('\n') + 1), "EDGE_SE3_PRIOR");
  ASSERT_EQ(fix.size(), 1u + 2u + 7u + 21u);
  EXPECT_EQ(fix[1], "1");
  EXPECT_NEAR(std::stod(fix[3]), 1.1, 1e-12);
  EXPECT_NEAR(std::stod(fix[8]), std::sin(0.05), 1e-12);     // qz of Rz(0.1)
  EXPECT_NEAR(std::stod(fix[10]), 1.0 / 2.25, 1e-12);        // I(0,0)
  EXPECT_EQ(std::stod(fix[10 + 11]), 0.0);                   // I(2,2): no height information
  EXPECT_NEAR(std::stod(fix[10 + 20]), 4.0 * 2500.0, 1e-6);  // I(5,5)
}

TEST(G2oWriter, WritesAtomicallyAndReportsFailures) {
  const testing::ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const std::string path = (dir / "graph.g2o").string();
  writeG2o(smallGraph(), path);
  std::ifstream in(path);
  std::stringstream content;
  content << in.rdbuf();
  EXPECT_EQ(content.str(), toG2oString(smallGraph()));
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename(), "graph.g2o");  // no temporary left behind
  }
  EXPECT_THROW(writeG2o(smallGraph(), "/nonexistent-dir/x/graph.g2o"), std::runtime_error);
  PoseGraph broken = smallGraph();
  broken.relatives[0].to = 42;
  EXPECT_THROW(toG2oString(broken), std::invalid_argument);
}

}  // namespace
}  // namespace pidloc
