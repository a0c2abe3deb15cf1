#include "pidloc/pipeline/hypothesis_grid.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc {
namespace {
constexpr double kDegree = M_PI / 180.0;

// Cells either side of the centre for a half-extent.
int halfCells(double half_extent, double cell) {
  return int(std::ceil(half_extent / cell));
}

double clampExtent(double sigma, double sigmas, double lo, double hi) {
  return std::clamp(sigmas * sigma, lo, hi);
}
}  // namespace

Eigen::Matrix3d planarCovariance(const Matrix6d& covariance) {
  const int axes[] = {0, 1, 5};
  Eigen::Matrix3d P;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) P(r, c) = covariance(axes[r], axes[c]);
  return 0.5 * (P + P.transpose());
}

Eigen::Vector3d planarError(const Pose2& estimate, const Pose2& reference) {
  return {estimate.x - reference.x, estimate.y - reference.y,
          wrapAngle(estimate.yaw - reference.yaw)};
}

HypothesisGrid::HypothesisGrid(const HypothesisGridConfig& config, const SearchErrorModel& searches,
                               const Pose2& anchor, const Eigen::Matrix3d& covariance)
    : config_(config), model_(searches), anchor_(anchor), reference_(anchor) {
  if (!(config.cell_m > 0.0) || !(config.cell_yaw_deg > 0.0)) {
    throw std::invalid_argument("HypothesisGrid: cell sizes must be positive");
  }
  Eigen::Matrix3d prior = 0.5 * (covariance + covariance.transpose());
  // A floor of a quarter cell keeps the prior invertible where the window was sure on an axis.
  prior.diagonal() +=
      Eigen::Vector3d(std::pow(0.25 * config.cell_m, 2), std::pow(0.25 * config.cell_m, 2),
                      std::pow(0.25 * config.cell_yaw_deg * kDegree, 2));
  prior_ = prior;
  const Eigen::Vector3d sigma = prior.diagonal().cwiseSqrt();
  nx_ = 2 * halfCells(clampExtent(sigma.x(), config.extent_sigmas, config.min_extent_m,
                                  config.max_extent_m),
                      config.cell_m) +
        1;
  ny_ = 2 * halfCells(clampExtent(sigma.y(), config.extent_sigmas, config.min_extent_m,
                                  config.max_extent_m),
                      config.cell_m) +
        1;
  nk_ = 2 * halfCells(clampExtent(sigma.z() / kDegree, config.extent_sigmas,
                                  config.min_extent_yaw_deg, config.max_extent_yaw_deg),
                      config.cell_yaw_deg) +
        1;
  const std::size_t cells = std::size_t(nx_) * ny_ * nk_;
  if (cells > kMaxHypotheses) {
    throw std::invalid_argument("HypothesisGrid: " + std::to_string(nx_) + " x " +
                                std::to_string(ny_) + " x " + std::to_string(nk_) +
                                " hypotheses exceed " + std::to_string(kMaxHypotheses) +
                                "; make relocalization.grid's cells larger or its extent smaller");
  }
  const Eigen::Matrix3d information = prior.inverse();
  log_posterior_.resize(cells);
  for (int k = 0; k < nk_; ++k) {
    for (int iy = 0; iy < ny_; ++iy) {
      for (int ix = 0; ix < nx_; ++ix) {
        const Eigen::Vector3d v(dx(ix), dy(iy), psi(k));
        log_posterior_[index(ix, iy, k)] = float(-0.5 * v.dot(information * v));
      }
    }
  }
}

double HypothesisGrid::psi(int ik) const {
  return (ik - (nk_ - 1) / 2) * config_.cell_yaw_deg * kDegree;
}

Pose2 HypothesisGrid::poseOf(const Eigen::Vector2d& d, double psi) const {
  const Eigen::Vector2d p =
      anchor_.translation() + d +
      Eigen::Rotation2Dd(psi) * (reference_.translation() - anchor_.translation());
  return {p.x(), p.y(), wrapAngle(reference_.yaw + psi)};
}

void HypothesisGrid::addMotion(const Pose2& motion) {
  const Eigen::Vector2d step = Eigen::Rotation2Dd(reference_.yaw) * motion.translation();
  reference_ = {reference_.x + step.x(), reference_.y + step.y(),
                wrapAngle(reference_.yaw + motion.yaw)};
  travelled_ += motion.translation().norm();
}

void HypothesisGrid::addSearch(const Pose2& found, double start_yaw) {
  if (!std::isfinite(found.x) || !std::isfinite(found.y) || !std::isfinite(start_yaw)) return;
  const double lever = (reference_.translation() - anchor_.translation()).norm();
  const double extra =
      std::pow(config_.odometry_drift * travelled_, 2) +
      (std::pow(config_.cell_m, 2) + std::pow(lever * config_.cell_yaw_deg * kDegree, 2)) / 12.0;
  const double core = std::pow(model_.core_sigma_m, 2) + extra;
  const double wide = std::pow(model_.lookalike_sigma_m, 2) + extra;
  const double w = std::clamp(model_.lookalike_weight, 1e-9, 1.0 - 1e-9);
  const double log_core = std::log(1.0 - w) - 0.5 * std::log(core);
  const double log_wide = std::log(w) - 0.5 * std::log(wide);
  const Eigen::Vector2d across(-std::sin(start_yaw), std::cos(start_yaw));
  for (int k = 0; k < nk_; ++k) {
    // nu = a . (found - q_k) - a . d, q_k the hypothesis (0, psi_k)'s position.
    const Pose2 q = poseOf(Eigen::Vector2d::Zero(), psi(k));
    const double c = across.dot(found.translation() - q.translation());
    for (int iy = 0; iy < ny_; ++iy) {
      const double row = c - across.y() * dy(iy);
      float* lp = &log_posterior_[index(0, iy, k)];
      for (int ix = 0; ix < nx_; ++ix) {
        const double nu = row - across.x() * dx(ix);
        const double u = 0.5 * nu * nu;
        const double a = log_core - u / core, b = log_wide - u / wide;
        const double hi = std::max(a, b);
        lp[ix] += float(hi + std::log1p(std::exp(std::min(a, b) - hi)));
      }
    }
  }
  ++searches_;
}

HypothesisGrid::Estimate HypothesisGrid::estimate() const {
  const auto best = std::max_element(log_posterior_.begin(), log_posterior_.end());
  const float top = *best;
  const std::size_t at = std::size_t(best - log_posterior_.begin());
  const int mx = int(at % nx_), my = int((at / nx_) % ny_), mk = int(at / (std::size_t(nx_) * ny_));
  Estimate estimate;
  estimate.mode = poseOf({dx(mx), dy(my)}, psi(mk));
  estimate.at_edge = mx == 0 || mx == nx_ - 1 || my == 0 || my == ny_ - 1 ||
                     (nk_ > 1 && (mk == 0 || mk == nk_ - 1));
  const Eigen::Vector2d across(-std::sin(estimate.mode.yaw), std::cos(estimate.mode.yaw));
  double total = 0.0, mass = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // offsets from the mode: x, y, yaw
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int k = 0; k < nk_; ++k) {
    const Pose2 q = poseOf(Eigen::Vector2d::Zero(), psi(k));
    const double yaw_offset = psi(k) - psi(mk);
    const bool yaw_in = std::abs(yaw_offset) <= config_.component_yaw_deg * kDegree + 1e-12;
    for (int iy = 0; iy < ny_; ++iy) {
      const float* lp = &log_posterior_[index(0, iy, k)];
      for (int ix = 0; ix < nx_; ++ix) {
        const double weight = std::exp(double(lp[ix] - top));
        total += weight;
        if (!yaw_in) continue;
        const Eigen::Vector2d offset =
            q.translation() + Eigen::Vector2d(dx(ix), dy(iy)) - estimate.mode.translation();
        if (std::abs(across.dot(offset)) > config_.component_m) continue;
        const Eigen::Vector3d v(offset.x(), offset.y(), yaw_offset);
        mass += weight;
        sum += weight * v;
        second += weight * v * v.transpose();
      }
    }
  }
  const Eigen::Vector3d mean = sum / mass;
  estimate.mass = mass / total;
  estimate.covariance = second / mass - mean * mean.transpose();
  // The grid cannot say more than its cells: a uniform cell's variance on each axis.
  estimate.covariance.diagonal() +=
      Eigen::Vector3d(std::pow(config_.cell_m, 2) / 12.0, std::pow(config_.cell_m, 2) / 12.0,
                      std::pow(config_.cell_yaw_deg * kDegree, 2) / 12.0);
  estimate.pose = {estimate.mode.x + mean.x(), estimate.mode.y + mean.y(),
                   wrapAngle(estimate.mode.yaw + mean.z())};
  return estimate;
}

}  // namespace pidloc
