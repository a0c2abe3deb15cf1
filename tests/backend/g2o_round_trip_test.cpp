// g2o export in standard types: an x-y-yaw fix is an EDGE_SE3_PRIOR with zero
// information on z, roll and pitch; g2o's own error functions (types_slam3d's EdgeSE3 and
// EdgeSE3Prior, written out below) weigh every edge as pidloc does; and a graph written and read
// back is the same problem: the same chi-square and the same batch solution.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "pidloc/backend/batch_optimizer.h"
#include "pidloc/backend/g2o_reader.h"
#include "pidloc/backend/g2o_writer.h"
#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/prior_factor.h"
#include "pidloc/factors/relative_pose_factor.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {

Matrix6d randomCovariance(std::mt19937_64& rng, double t_sigma, double r_sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  Matrix6d a;
  for (int i = 0; i < 36; ++i) a(i) = 0.2 * n(rng);
  Vector6d s;
  s << t_sigma, t_sigma, t_sigma, r_sigma, r_sigma, r_sigma;
  const Matrix6d l = s.asDiagonal() * (Matrix6d::Identity() + a);
  return l * l.transpose();
}

// A 30-pose drive: odometry between consecutive poses, a prior on the first, a fix on every
// fourth, all with correlated covariances, and an initial guess off the truth.
PoseGraph drive() {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  PoseGraph g;
  Pose3 truth = Pose3::Identity();
  std::vector<Pose3> truths;
  for (int k = 0; k < 30; ++k) {
    truths.push_back(truth);
    const Pose3 step = toPose3({1.0, 0.05 * n(rng), 0.03 * n(rng)});
    truth = truth * step;
  }
  for (int k = 0; k < 30; ++k) {
    Pose3 guess = truths[k];
    guess.translation() += 0.3 * Eigen::Vector3d(n(rng), n(rng), 0.2 * n(rng));
    guess.linear() = guess.linear() * Eigen::AngleAxisd(0.02 * n(rng), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(0.01 * n(rng), Eigen::Vector3d::UnitX()).matrix();
    g.poses[k] = guess;
    if (k > 0)
      g.relatives.push_back(
          {k - 1, k, truths[k - 1].inverse() * truths[k], randomCovariance(rng, 0.05, 0.005)});
    if (k % 4 == 1) {
      const Pose2 t = toPose2(truths[k]);
      Eigen::Matrix3d c = randomCovariance(rng, 0.8, 0.03).topLeftCorner<3, 3>();
      c.row(2) *= 0.05;  // yaw in radians: a sigma of a few degrees
      c.col(2) *= 0.05;
      g.absolutes.push_back(
          {k, {t.x + 0.5 * n(rng), t.y + 0.5 * n(rng), t.yaw + 0.02 * n(rng)}, c});
    }
  }
  g.priors.push_back({0, truths[0], randomCovariance(rng, 0.1, 0.01)});
  return g;
}

// types_slam3d's toVectorMQT: translation, then the quaternion's vector part with qw >= 0.
Vector6d toVectorMqt(const Pose3& t) {
  Eigen::Quaterniond q(t.linear());
  if (q.w() < 0) q.coeffs() *= -1.0;
  Vector6d v;
  v << t.translation(), q.vec();
  return v;
}

// The chi-square of the graph at its poses as g2o computes it from the file's lines:
// EdgeSE3 e = toVectorMQT(Z^-1 (T_a^-1 T_b)), EdgeSE3Prior e = toVectorMQT(Z^-1 T) (identity
// offset); chi2 = e^T I e.
double g2oChiSquare(const std::string& text) {
  const PoseGraph read = parseG2o(text, "<g2o>");  // for the poses
  std::istringstream lines(text);
  double chi2 = 0.0;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream w(line);
    std::string tag;
    w >> tag;
    const bool relative = tag == "EDGE_SE3:QUAT", prior = tag == "EDGE_SE3_PRIOR";
    if (!relative && !prior) continue;
    long long a, b;
    w >> a >> b;
    double v[7];
    for (double& x : v) w >> x;
    Pose3 z = Pose3::Identity();
    z.translation() << v[0], v[1], v[2];
    z.linear() = Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized().toRotationMatrix();
    Matrix6d info;
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) w >> info(i, j), info(j, i) = info(i, j);
    const Pose3 estimate =
        relative ? Pose3(read.poses.at(a).inverse() * read.poses.at(b)) : read.poses.at(a);
    const Vector6d e = toVectorMqt(z.inverse() * estimate);
    chi2 += e.dot(info * e);
  }
  return chi2;
}

// pidloc's chi-square of the same graph: each factor's e^T Sigma^-1 e.
double pidlocChiSquare(const PoseGraph& g) {
  double chi2 = 0.0;
  for (const RelativeEdge& e : g.relatives) {
    const Eigen::VectorXd r = RelativePoseFactor(e.measured, e.covariance)
                                  .evaluateError(g.poses.at(e.from), g.poses.at(e.to));
    chi2 += r.dot(e.covariance.inverse() * r);
  }
  for (const PriorEdge& e : g.priors) {
    const Eigen::VectorXd r =
        PriorFactor(e.measured, e.covariance).evaluateError(g.poses.at(e.key));
    chi2 += r.dot(e.covariance.inverse() * r);
  }
  for (const AbsoluteEdge& e : g.absolutes) {
    const Eigen::Vector3d r = AbsolutePoseFactor(e.measured, e.covariance).error(g.poses.at(e.key));
    chi2 += r.dot(e.covariance.inverse() * r);
  }
  return chi2;
}

TEST(G2oExport, FixesAreStandardPriorsWithNoInformationOnHeightRollAndPitch) {
  const PoseGraph g = drive();
  const std::string text = toG2oString(g);
  EXPECT_EQ(text.find("EDGE_PIDLOC"), std::string::npos);
  std::istringstream lines(text);
  int priors = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("EDGE_SE3_PRIOR", 0) == 0) ++priors;
    // Only g2o's standard types_slam3d tags.
    const std::string tag = line.substr(0, line.find(' '));
    EXPECT_TRUE(tag == "VERTEX_SE3:QUAT" || tag == "EDGE_SE3:QUAT" || tag == "PARAMS_SE3OFFSET" ||
                tag == "EDGE_SE3_PRIOR")
        << tag;
  }
  EXPECT_EQ(priors, int(g.priors.size() + g.absolutes.size()));
}

// At the solution the errors are small, so g2o's quaternion errors and pidloc's rotation
// vectors agree to first order: the two chi-squares match to a fraction of a percent.
TEST(G2oExport, G2osErrorFunctionsWeighEveryEdgeAsPidlocDoes) {
  PoseGraph g = drive();
  const BatchResult solved = optimizeBatch(g, BatchOptions{MEstimator::none(), 0.0});
  ASSERT_TRUE(solved.usable);
  g.poses = solved.poses;
  const double ours = pidlocChiSquare(g), theirs = g2oChiSquare(toG2oString(g));
  EXPECT_GT(ours, 1.0);  // not trivially zero
  EXPECT_NEAR(theirs / ours, 1.0, 5e-3) << ours << " " << theirs;
}

TEST(G2oExport, AGraphWrittenAndReadBackIsTheSameProblem) {
  const testing::ScratchDir scratch;
  const PoseGraph g = drive();
  const std::string path = (scratch.path() / "graph.g2o").string();
  writeG2o(g, path);
  const PoseGraph back = readG2o(path);
  ASSERT_EQ(back.poses.size(), g.poses.size());
  ASSERT_EQ(back.relatives.size(), g.relatives.size());
  ASSERT_EQ(back.priors.size(), g.priors.size());
  ASSERT_EQ(back.absolutes.size(), g.absolutes.size());
  for (std::size_t i = 0; i < g.absolutes.size(); ++i) {
    EXPECT_EQ(back.absolutes[i].key, g.absolutes[i].key);
    EXPECT_NEAR(back.absolutes[i].measured.yaw, g.absolutes[i].measured.yaw, 1e-12);
    EXPECT_TRUE(back.absolutes[i].covariance.isApprox(g.absolutes[i].covariance, 1e-9));
  }
  for (std::size_t i = 0; i < g.relatives.size(); ++i)
    EXPECT_TRUE(back.relatives[i].covariance.isApprox(g.relatives[i].covariance, 1e-9));
  EXPECT_NEAR(pidlocChiSquare(back), pidlocChiSquare(g), 1e-9 * pidlocChiSquare(g));

  const BatchOptions options{MEstimator::huber(), 0.99};
  const BatchResult a = optimizeBatch(g, options), b = optimizeBatch(back, options);
  ASSERT_TRUE(a.usable && b.usable);
  EXPECT_NEAR(b.final_cost, a.final_cost, 1e-8 * a.final_cost);
  EXPECT_EQ(b.absolute_used, a.absolute_used);
  for (const auto& [key, pose] : a.poses)
    EXPECT_LT((b.poses.at(key).translation() - pose.translation()).norm(), 1e-7) << key;
}

// A graph without a prior, its first pose held fixed: written as g2o's FIX after the vertices,
// read back into `fixed`, and solved by the batch with that pose where it was.
TEST(G2oExport, AFixedVertexIsWrittenAsFixAndReadBack) {
  const testing::ScratchDir scratch;
  PoseGraph g = drive();
  g.priors.clear();
  g.fixed = {0};
  const std::string text = toG2oString(g);
  const std::size_t fix_line = text.find("\nFIX 0\n");
  ASSERT_NE(fix_line, std::string::npos) << text.substr(0, 400);
  EXPECT_GT(fix_line, text.rfind("VERTEX_SE3:QUAT"));  // g2o fixes only a vertex it has read
  EXPECT_LT(fix_line, text.find("EDGE_SE3:QUAT"));

  const std::string path = (scratch.path() / "graph.g2o").string();
  writeG2o(g, path);
  const PoseGraph back = readG2o(path);
  EXPECT_EQ(back.fixed, std::set<Key>{0});

  const BatchOptions options{MEstimator::huber(), 0.99};
  const BatchResult a = optimizeBatch(g, options), b = optimizeBatch(back, options);
  ASSERT_TRUE(a.usable && b.usable);
  EXPECT_TRUE(a.poses.at(0).isApprox(g.poses.at(0), 1e-12));
  EXPECT_TRUE(b.poses.at(0).isApprox(g.poses.at(0), 1e-12));
  for (const auto& [key, pose] : a.poses)
    EXPECT_LT((b.poses.at(key).translation() - pose.translation()).norm(), 1e-7) << key;
  // Nothing else holds that pose: without FIX the fixes move it off its initial guess.
  PoseGraph loose = g;
  loose.fixed.clear();
  EXPECT_GT((optimizeBatch(loose, options).poses.at(0).translation() - g.poses.at(0).translation())
                .norm(),
            0.01);
}

// What parseG2o says of `text` read as graph.g2o: its error, or "no error".
std::string message(const std::string& text) {
  try {
    parseG2o(text, "graph.g2o");
  } catch (const std::runtime_error& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(G2oReader, ReadsAFixLineOfOneOrMoreVertices) {
  const std::string vertices =
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n"
      "VERTEX_SE3:QUAT 2 2 0 0 0 0 0 1\n";
  EXPECT_EQ(parseG2o(vertices + "FIX 0 2\n", "graph.g2o").fixed, (std::set<Key>{0, 2}));
  EXPECT_EQ(parseG2o(vertices + "FIX 1\nFIX 2\n", "graph.g2o").fixed, (std::set<Key>{1, 2}));
  EXPECT_TRUE(parseG2o(vertices, "graph.g2o").fixed.empty());
  EXPECT_NE(message(vertices + "FIX\n").find("graph.g2o:4: expected an integer id (fixed vertex)"),
            std::string::npos);
  EXPECT_NE(message(vertices + "FIX 7\n").find("names pose 7"), std::string::npos);
  EXPECT_NE(message(vertices + "FIX 1 x\n").find("graph.g2o:4: expected an integer id"),
            std::string::npos);
}

TEST(G2oReader, NamesTheFileTheLineAndWhatItExpected) {
  const std::string good = toG2oString(drive());
  EXPECT_NE(message(good + "EDGE_PIDLOC_XYYAW 3 1 2 0.1 1 0 0 1 0 1\n").find("graph.g2o:"),
            std::string::npos);
  EXPECT_NE(message("VERTEX_SE3:QUAT 0 1 2 3 0 0 0\n").find("graph.g2o:1: expected a number (qw)"),
            std::string::npos);
  EXPECT_NE(message("VERTEX_SE3:QUAT 0 1 2 3 0 0 0 2\n").find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(message("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nEDGE_SE3_PRIOR 0 3 0 0 0 0 0 0 1 " +
                    std::string(21 * 2, ' ').replace(0, 1, "1") + "\n")
                .find("PARAMS_SE3OFFSET 3"),
            std::string::npos);
  EXPECT_NE(message("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1 7\n").find("the end of the line"),
            std::string::npos);
}

}  // namespace
}  // namespace pidloc
