#include "pidloc/backend/g2o_reader.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "pidloc/backend/g2o_error_frame.h"

namespace pidloc {
namespace {

class LineReader {
 public:
  LineReader(const std::string& source, int number, const std::string& line)
      : where_(source + ":" + std::to_string(number)), words_(line) {}

  [[noreturn]] void fail(const std::string& expected) const {
    throw std::runtime_error(where_ + ": expected " + expected);
  }
  Key key(const char* what) {
    long long k;
    if (!(words_ >> k)) fail(std::string("an integer id (") + what + ")");
    return Key(k);
  }
  double number(const char* what) {
    std::string word;
    if (!(words_ >> word)) fail(std::string("a number (") + what + ")");
    try {
      std::size_t used = 0;
      const double v = std::stod(word, &used);
      if (used == word.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    fail(std::string("a finite number (") + what + "), found '" + word + "'");
  }
  Pose3 pose() {
    const double x = number("x"), y = number("y"), z = number("z");
    const double qx = number("qx"), qy = number("qy"), qz = number("qz"), qw = number("qw");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (std::abs(q.norm() - 1.0) > 1e-6) fail("a unit quaternion (qx qy qz qw)");
    Pose3 p = Pose3::Identity();
    p.linear() = q.normalized().toRotationMatrix();
    p.translation() = Eigen::Vector3d(x, y, z);
    return p;
  }
  Matrix6d information() {
    Matrix6d m;
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) m(i, j) = m(j, i) = number("information, upper triangle");
    return m;
  }
  bool atEnd() {
    words_ >> std::ws;
    return words_.eof();
  }
  void end() {
    std::string extra;
    if (words_ >> extra) fail("the end of the line, found '" + extra + "'");
  }

 private:
  std::string where_;
  std::istringstream words_;
};

// pidloc's covariance from the information of g2o's error, e = B e_g2o: Sigma = B I^-1 B^T.
template <int N>
Eigen::Matrix<double, N, N> covarianceFrom(const Eigen::Matrix<double, N, N>& b,
                                           const Eigen::Matrix<double, N, N>& information) {
  const Eigen::Matrix<double, N, N> c = b * information.inverse() * b.transpose();
  return 0.5 * (c + c.transpose());
}

}  // namespace

PoseGraph parseG2o(const std::string& text, const std::string& source) {
  PoseGraph graph;
  std::set<int> identity_offsets;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    std::istringstream first(line);
    std::string tag;
    if (!(first >> tag) || tag[0] == '#') continue;
    LineReader in(source, number, line.substr(line.find(tag) + tag.size()));
    if (tag == "VERTEX_SE3:QUAT") {
      const Key k = in.key("vertex");
      graph.poses[k] = in.pose();
    } else if (tag == "FIX") {
      // g2o fixes every vertex the line names.
      graph.fixed.insert(in.key("fixed vertex"));
      while (!in.atEnd()) graph.fixed.insert(in.key("fixed vertex"));
    } else if (tag == "EDGE_SE3:QUAT") {
      RelativeEdge e;
      e.from = in.key("from");
      e.to = in.key("to");
      e.measured = in.pose();
      e.covariance = covarianceFrom<6>(pidlocFromG2oError(e.measured.linear()), in.information());
      graph.relatives.push_back(e);
    } else if (tag == "PARAMS_SE3OFFSET") {
      const int id = int(in.key("parameter"));
      if (!in.pose().isApprox(Pose3::Identity(), 1e-12))
        in.fail("an identity sensor offset (pidloc's priors are on the vertex itself)");
      identity_offsets.insert(id);
    } else if (tag == "EDGE_SE3_PRIOR") {
      const Key k = in.key("vertex");
      const int offset = int(in.key("parameter"));
      if (!identity_offsets.count(offset))
        in.fail("a PARAMS_SE3OFFSET " + std::to_string(offset) + " line before this prior");
      const Pose3 measured = in.pose();
      const Matrix6d information = in.information();
      const bool planar = information.row(2).isZero(0.0) && information.row(3).isZero(0.0) &&
                          information.row(4).isZero(0.0);
      if (planar) {
        // An x-y-yaw fix: undo B3 = diag(R2(yaw_m), 2) on the (x, y, qz) block.
        AbsoluteEdge e;
        e.key = k;
        const double yaw = std::atan2(measured.linear()(1, 0), measured.linear()(0, 0));
        e.measured = Pose2{measured.translation().x(), measured.translation().y(), yaw};
        Eigen::Matrix3d info3;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            info3(i, j) = information(kPlanarG2oAxes[i], kPlanarG2oAxes[j]);
        e.covariance = covarianceFrom<3>(planarPidlocFromG2oError(yaw), info3);
        graph.absolutes.push_back(e);
      } else {
        graph.priors.push_back(
            {k, measured, covarianceFrom<6>(pidlocFromG2oError(measured.linear()), information)});
      }
    } else {
      in.fail("VERTEX_SE3:QUAT, FIX, EDGE_SE3:QUAT, PARAMS_SE3OFFSET or EDGE_SE3_PRIOR, found '" +
              tag + "'");
    }
    in.end();
  }
  try {
    validatePoseGraph(graph);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
  return graph;
}

PoseGraph readG2o(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": expected a readable g2o file, found none");
  std::stringstream text;
  text << file.rdbuf();
  return parseG2o(text.str(), path);
}

}  // namespace pidloc
