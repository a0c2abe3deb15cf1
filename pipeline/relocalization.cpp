#include "pidloc/pipeline/relocalization.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

namespace pidloc {
namespace {
constexpr double kDegree = M_PI / 180.0;
}  // namespace

std::optional<std::string> LockMonitor::beyondCapture(const Matrix6d& covariance) const {
  // Translation first, rotation second in lie.h's tangent; yaw is the rotation about z, which
  // for a nearly level vehicle is the map's heading.
  const Eigen::Matrix2d xy =
      0.5 * (covariance.topLeftCorner<2, 2>() + covariance.topLeftCorner<2, 2>().transpose());
  const double sigma_xy = std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(xy, Eigen::EigenvaluesOnly)
                        .eigenvalues()
                        .maxCoeff()));
  const double sigma_yaw = std::sqrt(std::max(0.0, covariance(5, 5))) / kDegree;
  if (sigma_xy > config_.capture_sigma_xy_m) {
    return fmt::format(
        "the prediction's 1-sigma {:.1f} m exceeds the tracker's capture range "
        "({:.1f} m)",
        sigma_xy, config_.capture_sigma_xy_m);
  }
  if (sigma_yaw > config_.capture_sigma_yaw_deg) {
    return fmt::format(
        "the prediction's yaw 1-sigma {:.1f} deg exceeds the tracker's capture "
        "range ({:.1f} deg)",
        sigma_yaw, config_.capture_sigma_yaw_deg);
  }
  return std::nullopt;
}

std::optional<std::string> LockMonitor::lose(std::optional<std::string> reason) {
  if (reason) {
    lost_ = true;
    rejections_in_row_ = searches_in_row_ = 0;
  }
  return reason;
}

std::optional<std::string> LockMonitor::beforeFix(const Matrix6d& predicted_covariance) {
  return lose(beyondCapture(predicted_covariance));
}

std::optional<std::string> LockMonitor::afterFix(bool accepted) {
  rejections_in_row_ = accepted ? 0 : rejections_in_row_ + 1;
  if (rejections_in_row_ < config_.lost_after_rejections) return std::nullopt;
  return lose(fmt::format("{} fixes in a row failed the gate", rejections_in_row_));
}

std::optional<std::string> LockMonitor::afterSearch(bool accepted,
                                                    const Matrix6d& window_covariance) {
  searches_in_row_ = accepted ? searches_in_row_ + 1 : 0;
  if (searches_in_row_ < config_.agree_searches || beyondCapture(window_covariance)) {
    return std::nullopt;
  }
  const std::string how =
      fmt::format("{} searches in a row passed the gate and the window is inside the capture range",
                  searches_in_row_);
  lost_ = false;
  rejections_in_row_ = searches_in_row_ = 0;
  return how;
}

Eigen::Matrix3d searchCovariance(const RelocalizationConfig& c, double yaw) {
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  covariance.topLeftCorner<2, 2>() =
      R * Eigen::Vector2d(c.search_sigma_along_m, c.search_sigma_cross_m).cwiseAbs2().asDiagonal() *
      R.transpose();
  covariance(2, 2) = std::pow(c.search_sigma_yaw_deg * kDegree, 2);
  return covariance;
}

}  // namespace pidloc
