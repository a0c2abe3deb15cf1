#include "pidloc/eval/trajectory_alignment.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc::eval {

std::string_view alignmentName(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone:
      return "none";
    case Alignment::kSe3:
      return "se3";
    case Alignment::kSim3:
      return "sim3";
  }
  return "none";
}

std::optional<Alignment> parseAlignment(std::string_view name) {
  if (name == "none") return Alignment::kNone;
  if (name == "se3") return Alignment::kSe3;
  if (name == "sim3") return Alignment::kSim3;
  return std::nullopt;
}

Eigen::Vector3d Similarity3::apply(const Eigen::Vector3d& point) const {
  return scale * (rotation * point) + translation;
}

Pose3 Similarity3::apply(const Pose3& pose) const {
  Pose3 moved = Pose3::Identity();
  moved.linear() = rotation * pose.linear();
  moved.translation() = apply(Eigen::Vector3d(pose.translation()));
  return moved;
}

std::vector<Pose3> Similarity3::apply(const std::vector<Pose3>& poses) const {
  std::vector<Pose3> moved;
  moved.reserve(poses.size());
  for (const Pose3& pose : poses) moved.push_back(apply(pose));
  return moved;
}

Similarity3 umeyamaAlignment(const std::vector<Eigen::Vector3d>& source,
                             const std::vector<Eigen::Vector3d>& target, bool estimate_scale) {
  if (source.size() != target.size()) {
    throw std::invalid_argument("alignment needs paired points: " + std::to_string(source.size()) +
                                " estimated positions, " + std::to_string(target.size()) +
                                " ground-truth positions");
  }
  if (source.empty()) throw std::invalid_argument("alignment needs at least one position");

  const double n = static_cast<double>(source.size());
  Eigen::Vector3d mean_source = Eigen::Vector3d::Zero(), mean_target = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    mean_source += source[i];
    mean_target += target[i];
  }
  mean_source /= n;
  mean_target /= n;

  // Cross-covariance of the centred point sets and the variance of the source (Umeyama eq. 38).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double source_variance = 0.0, target_variance = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector3d s = source[i] - mean_source;
    covariance += (target[i] - mean_target) * s.transpose();
    source_variance += s.squaredNorm();
    target_variance += (target[i] - mean_target).squaredNorm();
  }
  covariance /= n;
  source_variance /= n;
  target_variance /= n;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  // S flips the last axis when U V^T would be a reflection (eq. 43), so R stays in SO(3).
  Eigen::Vector3d s_diagonal = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s_diagonal.z() = -1.0;

  Similarity3 result;
  result.rotation = svd.matrixU() * s_diagonal.asDiagonal() * svd.matrixV().transpose();
  if (estimate_scale) {
    if (source_variance <= 1e-18) {
      throw std::invalid_argument(
          "sim3 alignment needs estimated positions that do not all coincide");
    }
    // A target that never moves (spread under a micrometre) would be fitted by shrinking the
    // estimate to a point: scale 0 and an error of 0, whatever the estimate.
    if (target_variance <= 1e-12) {
      throw std::invalid_argument(fmt::format(
          "sim3 alignment needs a ground truth that moves: its positions spread {:.3g} m (RMS)",
          std::sqrt(target_variance)));
    }
    result.scale = svd.singularValues().dot(s_diagonal) / source_variance;
  }
  result.translation = mean_target - result.scale * result.rotation * mean_source;
  return result;
}

Similarity3 alignTrajectory(const std::vector<Pose3>& estimate,
                            const std::vector<Pose3>& ground_truth, Alignment alignment) {
  if (alignment == Alignment::kNone) return Similarity3{};
  return umeyamaAlignment(positionsOf(estimate), positionsOf(ground_truth),
                          alignment == Alignment::kSim3);
}

std::vector<Eigen::Vector3d> positionsOf(const std::vector<Pose3>& poses) {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(poses.size());
  for (const Pose3& pose : poses) positions.emplace_back(pose.translation());
  return positions;
}

}  // namespace pidloc::eval
