#include "pidloc/backend/g2o_writer.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "pidloc/backend/g2o_error_frame.h"

namespace pidloc {
namespace {

void writePose(std::ostream& out, const Pose3& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d& t = pose.translation();
  out << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z()
      << ' ' << q.w();
}

template <int N>
void writeUpperTriangle(std::ostream& out, const Eigen::Matrix<double, N, N>& information) {
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) out << ' ' << information(i, j);
  }
}

// Information for g2o's (R_m^T dt, q_vec) error from pidloc's covariance of (dt, theta).
Matrix6d g2oInformation(const Pose3& measured, const Matrix6d& covariance) {
  const Matrix6d b = pidlocFromG2oError(measured.linear());
  const Matrix6d out = b.transpose() * covariance.inverse() * b;
  return 0.5 * (out + out.transpose());
}

// The x-y-yaw fix as a 6-DoF prior: zero information on z, qx and qy (see g2o_writer.h).
Matrix6d g2oInformation(const Pose2& measured, const Eigen::Matrix3d& covariance) {
  const Eigen::Matrix3d b = planarPidlocFromG2oError(measured.yaw);
  const Eigen::Matrix3d information = b.transpose() * covariance.inverse() * b;
  Matrix6d out = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out(kPlanarG2oAxes[i], kPlanarG2oAxes[j]) = 0.5 * (information(i, j) + information(j, i));
  return out;
}

}  // namespace

std::string toG2oString(const PoseGraph& graph) {
  validatePoseGraph(graph);
  std::ostringstream out;
  out << std::setprecision(17);
  for (const auto& [key, pose] : graph.poses) {
    out << "VERTEX_SE3:QUAT " << key << ' ';
    writePose(out, pose);
    out << '\n';
  }
  // After the vertices: g2o fixes only a vertex it has already read.
  for (const Key key : graph.fixed) out << "FIX " << key << '\n';
  for (const RelativeEdge& e : graph.relatives) {
    out << "EDGE_SE3:QUAT " << e.from << ' ' << e.to << ' ';
    writePose(out, e.measured);
    writeUpperTriangle<6>(out, g2oInformation(e.measured, e.covariance));
    out << '\n';
  }
  if (!graph.priors.empty() || !graph.absolutes.empty())
    out << "PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n";
  for (const PriorEdge& e : graph.priors) {
    out << "EDGE_SE3_PRIOR " << e.key << " 0 ";
    writePose(out, e.measured);
    writeUpperTriangle<6>(out, g2oInformation(e.measured, e.covariance));
    out << '\n';
  }
  for (const AbsoluteEdge& e : graph.absolutes) {
    // z is unobserved by the fix: the vertex's own height keeps g2o's (zero-weight) error at 0.
    Pose3 measured = Pose3::Identity();
    measured.linear() = Eigen::AngleAxisd(e.measured.yaw, Eigen::Vector3d::UnitZ()).matrix();
    measured.translation() =
        Eigen::Vector3d(e.measured.x, e.measured.y, graph.poses.at(e.key).translation().z());
    out << "EDGE_SE3_PRIOR " << e.key << " 0 ";
    writePose(out, measured);
    writeUpperTriangle<6>(out, g2oInformation(e.measured, e.covariance));
    out << '\n';
  }
  return out.str();
}

void writeG2o(const PoseGraph& graph, const std::string& path) {
  const std::string text = toG2oString(graph);
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error("writeG2o: cannot open " + temporary + " for writing");
    file << text;
    file.flush();
    if (!file) {
      std::remove(temporary.c_str());
      throw std::runtime_error("writeG2o: failed writing " + temporary);
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error("writeG2o: cannot rename " + temporary + " to " + path);
  }
}

}  // namespace pidloc
