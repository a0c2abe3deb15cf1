#include "pidloc/frontend/pidloc/localization_metrics.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace pidloc {
namespace {
constexpr double kChiSquare3Dof95 = 7.814727903251178;  // chi-square quantile, 3 DoF, 0.95
}  // namespace

FrameError frameError(const Pose2& est, const Pose2& truth, double latency_ms,
                      const std::optional<Eigen::Matrix3d>& covariance,
                      const std::optional<Pose2>& start) {
  FrameError e;
  const Eigen::Vector2d d(est.x - truth.x, est.y - truth.y);
  e.position_m = d.norm();
  const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
  e.along_m = c * d.x() + s * d.y();
  e.across_m = -s * d.x() + c * d.y();
  e.longitudinal_m = std::abs(e.along_m);
  e.lateral_m = std::abs(e.across_m);
  e.yaw_deg = std::abs(wrapAngle(est.yaw - truth.yaw)) * 180.0 / M_PI;
  e.latency_ms = latency_ms;
  if (covariance) {
    const Eigen::Vector3d r(d.x(), d.y(), wrapAngle(est.yaw - truth.yaw));
    e.nees = r.dot(covariance->ldlt().solve(r));
    e.inside_95 = *e.nees <= kChiSquare3Dof95;
    const Eigen::Vector2d ahead(std::cos(est.yaw), std::sin(est.yaw)), left(-ahead.y(), ahead.x());
    const Eigen::Matrix2d& xy = covariance->topLeftCorner<2, 2>();
    e.nees_axes = Eigen::Vector3d(std::pow(ahead.dot(d), 2) / ahead.dot(xy * ahead),
                                  std::pow(left.dot(d), 2) / left.dot(xy * left),
                                  r.z() * r.z() / (*covariance)(2, 2));
  }
  if (start) {
    RefinementSample r;
    r.start_error = Eigen::Vector2d(start->x - truth.x, start->y - truth.y);
    r.final_error = d;
    r.start_yaw_error_deg = wrapAngle(start->yaw - truth.yaw) * 180.0 / M_PI;
    r.final_yaw_error_deg = wrapAngle(est.yaw - truth.yaw) * 180.0 / M_PI;
    r.start_yaw_deg = std::abs(r.start_yaw_error_deg);
    r.final_yaw_deg = e.yaw_deg;
    e.refinement = r;
  }
  return e;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

namespace {
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}
}  // namespace

double recall(const std::vector<double>& errors, double limit) {
  std::size_t n = 0;
  for (double x : errors) n += x < limit;
  return errors.empty() ? 0.0 : double(n) / double(errors.size());
}

std::string frameErrorsCsv(const std::vector<FrameError>& errors) {
  std::string csv =
      "position_m,lateral_m,longitudinal_m,yaw_deg,latency_ms,nees,start_position_m,"
      "start_yaw_deg,error_x_m,error_y_m,start_error_x_m,start_error_y_m,error_yaw_deg,"
      "start_error_yaw_deg,along_m,across_m,nees_along,nees_across,nees_yaw\n";
  for (const FrameError& e : errors) {
    csv += fmt::format("{:.6f},{:.6f},{:.6f},{:.6f},{:.3f},{}", e.position_m, e.lateral_m,
                       e.longitudinal_m, e.yaw_deg, e.latency_ms,
                       e.nees ? fmt::format("{:.6f}", *e.nees) : std::string());
    if (const auto& r = e.refinement) {
      csv += fmt::format(",{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}",
                         r->start_error.norm(), r->start_yaw_deg, r->final_error.x(),
                         r->final_error.y(), r->start_error.x(), r->start_error.y(),
                         r->final_yaw_error_deg, r->start_yaw_error_deg);
    } else {
      csv += ",,,,,,,,";
    }
    csv += fmt::format(",{:.6f},{:.6f}", e.along_m, e.across_m);
    if (const auto& z = e.nees_axes) {
      csv += fmt::format(",{:.6f},{:.6f},{:.6f}\n", z->x(), z->y(), z->z());
    } else {
      csv += ",,,\n";
    }
  }
  return csv;
}

LocalizationMetrics summarize(const std::vector<FrameError>& errors) {
  if (errors.empty()) throw std::invalid_argument("localization metrics need at least one frame");
  std::vector<double> pos, lat, lon, yaw, ms, nees;
  std::size_t inside = 0;
  bool all_cov = true;
  std::vector<RefinementSample> starts;
  for (const FrameError& e : errors) {
    pos.push_back(e.position_m);
    lat.push_back(e.lateral_m);
    lon.push_back(e.longitudinal_m);
    yaw.push_back(e.yaw_deg);
    ms.push_back(e.latency_ms);
    if (e.nees) {
      nees.push_back(*e.nees);
      inside += *e.inside_95;
    } else {
      all_cov = false;
    }
    if (e.refinement) starts.push_back(*e.refinement);
  }
  LocalizationMetrics m;
  m.samples = errors.size();
  m.position_mean = mean(pos);
  m.position_median = median(pos);
  m.lateral_recall_1m = recall(lat, 1.0);
  m.lateral_recall_5m = recall(lat, 5.0);
  m.longitudinal_recall_1m = recall(lon, 1.0);
  m.longitudinal_recall_5m = recall(lon, 5.0);
  m.yaw_mean = mean(yaw);
  m.yaw_median = median(yaw);
  m.yaw_recall_1deg = recall(yaw, 1.0);
  m.yaw_recall_5deg = recall(yaw, 5.0);
  m.latency_median_ms = median(ms);
  if (all_cov) {
    m.nees_mean = mean(nees);
    m.coverage_95 = double(inside) / double(errors.size());
  }
  if (starts.size() == errors.size()) m.refinement = refinement(starts);
  return m;
}

std::string toJson(const LocalizationMetrics& m) {
  nlohmann::json j;
  j["samples"] = m.samples;
  j["position_error_m"] = {{"mean", m.position_mean}, {"median", m.position_median}};
  j["lateral_recall"] = {{"1m", m.lateral_recall_1m}, {"5m", m.lateral_recall_5m}};
  j["longitudinal_recall"] = {{"1m", m.longitudinal_recall_1m}, {"5m", m.longitudinal_recall_5m}};
  j["yaw_error_deg"] = {{"mean", m.yaw_mean}, {"median", m.yaw_median}};
  j["yaw_recall"] = {{"1deg", m.yaw_recall_1deg}, {"5deg", m.yaw_recall_5deg}};
  j["latency_ms"] = {{"median", m.latency_median_ms}};
  if (m.nees_mean) j["nees_mean"] = *m.nees_mean;
  if (m.coverage_95) j["coverage_95"] = *m.coverage_95;
  if (m.refinement) j["refinement"] = nlohmann::json::parse(refinementJson(*m.refinement));
  return j.dump(2) + "\n";
}

double meanMatchingCovarianceScale(const std::vector<FrameError>& errors) {
  double sum = 0.0;
  for (const FrameError& e : errors) {
    if (!e.nees) throw std::invalid_argument("covariance calibration: a frame has no covariance");
    sum += *e.nees;
  }
  if (errors.empty()) throw std::invalid_argument("covariance calibration: no frames");
  return std::max(sum / double(errors.size()) / 3.0, 1e-12);
}

std::vector<FrameError> withCovarianceScaled(std::vector<FrameError> errors, double scale) {
  for (FrameError& e : errors) {
    if (!e.nees) continue;
    e.nees = *e.nees / scale;
    e.inside_95 = *e.nees <= kChiSquare3Dof95;
    if (e.nees_axes) e.nees_axes = *e.nees_axes / scale;
  }
  return errors;
}

}  // namespace pidloc
