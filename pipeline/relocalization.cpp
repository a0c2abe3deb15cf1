#include "pidloc/pipeline/relocalization.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pidloc/factors/chi_square.h"
#include "pidloc/frontend/pidloc/localization_metrics.h"  // median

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
    searches_in_row_ = 0;
    rejected_.clear();
  }
  return reason;
}

std::optional<std::string> LockMonitor::beforeFix(const Matrix6d& predicted_covariance) {
  auto reason = lose(beyondCapture(predicted_covariance));
  if (reason) disproved_ = false;
  return reason;
}

std::optional<std::string> LockMonitor::afterFix(bool accepted, const FixOffset& fix) {
  if (accepted) {
    rejected_.clear();
  } else {
    rejected_.push_back(fix);
  }
  const int rejections_in_row = int(rejected_.size());
  if (rejections_in_row < config_.lost_after_rejections) return std::nullopt;
  disproved_ = true;
  return lose(fmt::format("{} fixes in a row failed the gate", rejections_in_row));
}

std::optional<std::string> LockMonitor::reanchors(const FixOffset& fix, bool fails_gate,
                                                  double agreement_confidence) const {
  if (!config_.reanchor || lost_ || !fails_gate ||
      int(rejected_.size()) + 1 < config_.lost_after_rejections || rejected_.empty()) {
    return std::nullopt;
  }
  const double gate = chiSquareQuantile(3, agreement_confidence);
  double worst = 0.0;
  for (const FixOffset& before : rejected_) {
    Eigen::Vector3d d = fix.offset - before.offset;
    d(2) = wrapAngle(d(2));
    const double m2 = d.dot((fix.covariance + before.covariance).ldlt().solve(d));
    if (!(m2 <= gate)) return std::nullopt;
    worst = std::max(worst, m2);
  }
  return fmt::format(
      "{} fixes in a row failed the gate {:.1f} m and {:.1f} deg from the prediction and agree "
      "with each other (Mahalanobis squared at most {:.1f}): the window is re-anchored on the last",
      rejected_.size() + 1, fix.offset.head<2>().norm(), std::abs(fix.offset(2)) / kDegree, worst);
}

Eigen::Matrix2d LockMonitor::doubtForSearches(const Eigen::Matrix2d& window_xy) const {
  if (!windowDisproved()) return window_xy;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(0.5 *
                                                             (window_xy + window_xy.transpose()));
  const double floor = std::pow(2.0 * config_.capture_sigma_xy_m, 2);
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(floor).asDiagonal() *
         eigen.eigenvectors().transpose();
}

bool LockMonitor::confirms(const Pose2& found, const Pose2& predicted) const {
  return (found.translation() - predicted.translation()).norm() <=
             2.0 * config_.capture_sigma_xy_m &&
         std::abs(wrapAngle(found.yaw - predicted.yaw)) <=
             2.0 * config_.capture_sigma_yaw_deg * kDegree;
}

std::optional<std::string> LockMonitor::afterSearch(bool confirmed,
                                                    const Matrix6d& window_covariance) {
  searches_in_row_ = confirmed ? searches_in_row_ + 1 : 0;
  if (searches_in_row_ < config_.agree_searches || beyondCapture(window_covariance)) {
    return std::nullopt;
  }
  const std::string how = fmt::format(
      "{} searches in a row passed the gate within the tracker's range of the prediction, and "
      "the window is inside the capture range",
      searches_in_row_);
  lost_ = disproved_ = false;
  searches_in_row_ = 0;
  rejected_.clear();
  return how;
}

Eigen::Matrix3d searchCovariance(const RelocalizationConfig& c, double yaw, bool along_observed) {
  const double along = along_observed ? c.search_sigma_along_m : c.search_sigma_along_unobserved_m;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  covariance.topLeftCorner<2, 2>() =
      R * Eigen::Vector2d(along, c.search_sigma_cross_m).cwiseAbs2().asDiagonal() * R.transpose();
  covariance(2, 2) = std::pow(c.search_sigma_yaw_deg * kDegree, 2);
  return covariance;
}

double lookalikeLogOdds(const RelocalizationConfig& c, const Pose2& prediction,
                        const Eigen::Matrix2d& predicted_xy_covariance, const Pose2& found) {
  if (c.lookalike_weight <= 0.0) return -std::numeric_limits<double>::infinity();
  const Eigen::Vector2d across(-std::sin(prediction.yaw), std::cos(prediction.yaw));
  const double nu = across.dot(found.translation() - prediction.translation());
  const double p = std::max(0.0, across.dot(predicted_xy_covariance * across));
  // log N(nu; 0, s) up to the constant both components share.
  const auto logNormal = [nu](double s) { return -0.5 * (nu * nu / s + std::log(s)); };
  const double w = c.lookalike_weight;
  return std::log(w) + logNormal(p + c.lookalike_sigma_m * c.lookalike_sigma_m) -
         std::log(1.0 - w) - logNormal(p + c.lookalike_core_sigma_m * c.lookalike_core_sigma_m);
}

std::vector<Pose2> probeStarts(const RelocalizationConfig& c, const Pose2& prediction) {
  const Eigen::Vector2d along(std::cos(prediction.yaw), std::sin(prediction.yaw));
  std::vector<Pose2> starts;
  for (int k = 0; k < c.probes; ++k) {
    const Eigen::Vector2d p =
        prediction.translation() + (k - 0.5 * (c.probes - 1)) * c.probe_spacing_m * along;
    starts.push_back({p.x(), p.y(), prediction.yaw});
  }
  return starts;
}

SearchFix combineProbes(const RelocalizationConfig& c, const Pose2& prediction,
                        const std::vector<Pose2>& outputs) {
  if (outputs.empty()) throw std::invalid_argument("combineProbes: no probe output");
  // Offsets from the prediction in its heading's frame; yaw as a wrapped difference.
  const Eigen::Vector2d along(std::cos(prediction.yaw), std::sin(prediction.yaw));
  const Eigen::Vector2d across(-along.y(), along.x());
  std::vector<double> a, x, yaw;
  for (const Pose2& o : outputs) {
    const Eigen::Vector2d d = o.translation() - prediction.translation();
    a.push_back(d.dot(along));
    x.push_back(d.dot(across));
    yaw.push_back(wrapAngle(o.yaw - prediction.yaw));
  }
  SearchFix fix;
  std::sort(a.begin(), a.end());
  fix.along_spread_m = a.back() - a.front();
  // The largest run of outputs within agree_along_m of each other along the road; of equal runs,
  // the first (the one farthest behind).
  double cluster_along = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::size_t j = i;
    double sum = 0.0;
    while (j < a.size() && a[j] - a[i] <= c.agree_along_m) sum += a[j++];
    if (int(j - i) > fix.agreeing) {
      fix.agreeing = int(j - i);
      cluster_along = sum / double(j - i);
    }
  }
  fix.along_observed = fix.agreeing >= c.agree_probes && outputs.size() >= 2;
  const double offset_along = fix.along_observed ? cluster_along : 0.0;
  const Eigen::Vector2d p = prediction.translation() + offset_along * along + median(x) * across;
  fix.pose = {p.x(), p.y(), wrapAngle(prediction.yaw + median(yaw))};
  fix.covariance = searchCovariance(c, prediction.yaw, fix.along_observed);
  return fix;
}

SearchErrorModel searchErrorModel(const RelocalizationConfig& c) {
  return {c.lookalike_core_sigma_m, c.lookalike_sigma_m, c.lookalike_weight};
}

}  // namespace pidloc
