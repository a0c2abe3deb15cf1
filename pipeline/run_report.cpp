#include "pidloc/pipeline/run_report.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <utility>

#include "pidloc/backend/pose_propagation.h"
#include "pidloc/eval/trajectory_metrics.h"
#include "pidloc/frontend/pidloc/localization_metrics.h"
#include "pidloc/frontend/pidloc/refinement.h"
#include "pidloc/geometry/lie.h"
#include "pidloc/pipeline/hypothesis_grid.h"

namespace pidloc {
namespace {
// Takes a map-frame (x, y, yaw) vector into the frame of a heading: along, across, yaw.
Eigen::Matrix3d toHeadingFrame(double yaw) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(-yaw).toRotationMatrix();
  return R;
}

// e^T P^-1 e, or nothing when P is not positive definite.
std::optional<double> neesOf(const Eigen::Vector3d& e, const Eigen::Matrix3d& P) {
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(0.5 * (P + P.transpose()));
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) return std::nullopt;
  return e.dot(ldlt.solve(e));
}

const char* decisionName(GateDecision d) {
  switch (d) {
    case GateDecision::kAccepted:
      return "accepted";
    case GateDecision::kRejectedByGate:
      return "rejected_by_gate";
    case GateDecision::kNotKeyframe:
      return "not_keyframe";
    case GateDecision::kNone:
      break;
  }
  return "none";
}

nlohmann::json statistics(std::vector<double> v) {
  if (v.empty()) return {{"median", nullptr}, {"mean", nullptr}, {"max", nullptr}, {"count", 0}};
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {{"median", median},
          {"mean", std::accumulate(v.begin(), v.end(), 0.0) / double(n)},
          {"max", v.back()},
          {"count", n}};
}

double degreesBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return angleBetween(a, b) * 180.0 / M_PI;
}

bool isFixGap(GapKind k) {
  return k == GapKind::kImage || k == GapKind::kMap || k == GapKind::kView;
}
}  // namespace

nlohmann::json odometryCheckToJson(const std::vector<FusionFrame>& frames,
                                   const std::vector<Pose3>* truth) {
  std::size_t checked = 0;
  std::vector<double> nis, odometry_errors, used_errors;
  nlohmann::json rejected = nlohmann::json::array();
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const OdometryCheckResult& c = frames[k].odometry_check;
    if (!c.checked) continue;
    ++checked;
    nis.push_back(c.nis);
    if (c.consistent) continue;
    rejected.push_back({{"frame", frames[k].index},
                        {"nis", c.nis},
                        {"odometry_speed_m_s", c.odometry_velocity.norm()},
                        {"accelerometer_speed_m_s", c.predicted_velocity.norm()}});
    const std::size_t i = frames[k].index;
    if (truth && i < truth->size() && i > 0) {
      const Eigen::Vector3d true_step = ((*truth)[i - 1].inverse() * (*truth)[i]).translation();
      const Eigen::Vector3d odometry_step =
          (frames[k - 1].odometry_pose.inverse() * frames[k].odometry_pose).translation();
      odometry_errors.push_back((odometry_step - true_step).norm());
      used_errors.push_back((c.motion.translation() - true_step).norm());
    }
  }
  nlohmann::json out = {{"checked", checked},
                        {"rejected", rejected.size()},
                        {"nis", statistics(nis)},
                        {"rejected_frames", rejected}};
  if (truth) {
    out["odometry_error_m"] = statistics(odometry_errors);
    out["used_error_m"] = statistics(used_errors);
  }
  return out;
}

nlohmann::json gravityToJson(const std::vector<FusionFrame>& frames,
                             const std::vector<Pose3>* truth) {
  std::size_t readings = 0, accepted = 0, rejected = 0;
  std::vector<double> magnitudes, accepted_errors, rejected_errors;
  for (const FusionFrame& f : frames) {
    if (!f.gravity) continue;
    ++readings;
    magnitudes.push_back(f.gravity->magnitude);
    const bool in = f.gravity_decision == GateDecision::kAccepted;
    const bool gated = f.gravity_decision == GateDecision::kRejectedByGate;
    accepted += in;
    rejected += gated;
    if (truth && f.index < truth->size() && (in || gated)) {
      (in ? accepted_errors : rejected_errors)
          .push_back(degreesBetween(upInBody((*truth)[f.index].linear()), f.gravity->up));
    }
  }
  nlohmann::json out = {{"readings", readings},
                        {"accepted", accepted},
                        {"rejected_by_gate", rejected},
                        {"discarded", readings - accepted - rejected},
                        {"magnitude_m_s2", statistics(magnitudes)}};
  if (truth) {
    out["tilt_error_deg"] = statistics(accepted_errors);
    out["rejected_tilt_error_deg"] = statistics(rejected_errors);
  }
  return out;
}

nlohmann::json heightToJson(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth,
                            double body_height) {
  std::size_t attempted = 0, no_data = 0, accepted = 0, rejected = 0;
  std::vector<double> residuals;
  double squares = 0.0;
  for (const FusionFrame& f : frames) {
    if (!f.height_attempted) continue;
    ++attempted;
    if (!f.terrain) {
      ++no_data;
      continue;
    }
    rejected += f.height_decision == GateDecision::kRejectedByGate;
    if (f.height_decision != GateDecision::kAccepted) continue;
    ++accepted;
    if (truth && f.index < truth->size()) {
      const Eigen::Vector3d p = (*truth)[f.index].translation();
      const double r = p.z() - f.terrain->heightAt(p.head<2>()) - body_height;
      residuals.push_back(std::abs(r));
      squares += r * r;
    }
  }
  nlohmann::json out = {{"attempted", attempted},
                        {"no_data", no_data},
                        {"accepted", accepted},
                        {"rejected_by_gate", rejected}};
  if (truth) {
    out["residual_m"] = statistics(residuals);
    out["residual_m"]["rmse"] = residuals.empty()
                                    ? nlohmann::json(nullptr)
                                    : nlohmann::json(std::sqrt(squares / double(residuals.size())));
  }
  return out;
}

nlohmann::json gapsToJson(const std::vector<FusionFrame>& frames) {
  nlohmann::json gaps = nlohmann::json::array();
  GapKind open = GapKind::kNone;
  std::size_t first = 0, last = 0, count = 0;
  auto close = [&] {
    if (open == GapKind::kNone) return;
    gaps.push_back(
        {{"kind", gapName(open)}, {"first_frame", first}, {"last_frame", last}, {"frames", count}});
    open = GapKind::kNone;
  };
  for (const FusionFrame& f : frames) {
    // Frames without a fix attempt neither open nor close a fix gap.
    const bool fix_frame = f.fix.has_value();
    if (!fix_frame && f.gap == GapKind::kNone && isFixGap(open)) continue;
    if (f.gap != open) {
      close();
      if (f.gap != GapKind::kNone) {
        open = f.gap;
        first = f.index;
        count = 0;
      }
    }
    if (f.gap != GapKind::kNone) {
      last = f.index;
      ++count;
    }
  }
  close();
  return gaps;
}

nlohmann::json fixesToJson(const std::vector<FusionFrame>& frames) {
  std::size_t attempted = 0, accepted = 0, rejected = 0, skipped = 0;
  for (const FusionFrame& f : frames) {
    if (!f.fix) continue;
    ++attempted;
    if (!f.fix->measured) ++skipped;
    if (f.fix->decision == GateDecision::kAccepted) ++accepted;
    if (f.fix->decision == GateDecision::kRejectedByGate) ++rejected;
  }
  return {{"attempted", attempted},
          {"accepted", accepted},
          {"rejected_by_gate", rejected},
          {"skipped", skipped}};
}

nlohmann::json measurementsToJson(const std::vector<FusionFrame>& frames) {
  nlohmann::json streams = nlohmann::json::object();
  for (const FusionFrame& f : frames) {
    for (const UnaryDecision& d : f.decisions) {
      nlohmann::json& s = streams[d.stream];
      if (s.is_null())
        s = {{"given", 0}, {"accepted", 0}, {"rejected_by_gate", 0}, {"not_keyframe", 0}};
      s["given"] = s["given"].get<int>() + 1;
      const char* key = d.decision == GateDecision::kAccepted         ? "accepted"
                        : d.decision == GateDecision::kRejectedByGate ? "rejected_by_gate"
                        : d.decision == GateDecision::kNotKeyframe    ? "not_keyframe"
                                                                      : nullptr;
      if (key) s[key] = s[key].get<int>() + 1;
    }
  }
  return streams;
}

namespace {
// Every fix that PIDLoc measured on a frame with a true pose, with that pose.
std::vector<std::pair<const FixAttempt*, Pose2>> measuredFixes(
    const std::vector<FusionFrame>& frames, const std::vector<Pose3>& truth) {
  std::vector<std::pair<const FixAttempt*, Pose2>> fixes;
  for (const FusionFrame& f : frames) {
    if (f.fix && f.fix->measured && f.index < truth.size())
      fixes.emplace_back(&*f.fix, toPose2(truth[f.index]));
  }
  return fixes;
}
}  // namespace

nlohmann::json fixRefinementToJson(const std::vector<FusionFrame>& frames,
                                   const std::vector<Pose3>& truth) {
  std::vector<RefinementSample> samples;
  for (const auto& [fix, t] : measuredFixes(frames, truth)) {
    samples.push_back(
        frameError(*fix->measured, t, 0.0, std::nullopt, fix->predicted).refinement.value());
  }
  return nlohmann::json::parse(refinementJson(refinement(samples)));
}

ErrorCorrelation errorCorrelation(const std::vector<Eigen::Vector2d>& errors, int max_lag) {
  ErrorCorrelation c;
  double power = 0.0;
  for (const Eigen::Vector2d& e : errors) power += e.squaredNorm();
  if (power <= 0.0) return c;
  bool positive = true;
  for (int lag = 1; lag <= max_lag && std::size_t(lag) < errors.size(); ++lag) {
    double sum = 0.0;
    for (std::size_t k = 0; k + std::size_t(lag) < errors.size(); ++k)
      sum += errors[k].dot(errors[k + std::size_t(lag)]);
    const double rho = sum / power;
    c.rho.push_back(rho);
    positive = positive && rho > 0.0;
    if (positive) c.integrated_time += 2.0 * rho;
  }
  return c;
}

nlohmann::json fixErrorCorrelationToJson(const std::vector<FusionFrame>& frames,
                                         const std::vector<Pose3>& truth, int max_lag) {
  std::vector<Eigen::Vector2d> errors;
  for (const auto& [fix, t] : measuredFixes(frames, truth))
    errors.push_back(fix->measured->translation() - t.translation());
  const ErrorCorrelation c = errorCorrelation(errors, max_lag);
  std::vector<int> lags(c.rho.size());
  for (std::size_t i = 0; i < lags.size(); ++i) lags[i] = int(i) + 1;
  return {{"fixes", errors.size()},
          {"lag_fixes", lags},
          {"rho", c.rho},
          {"integrated_time", c.integrated_time}};
}

nlohmann::json timingsToJson(const std::vector<FusionFrame>& frames, double wall_seconds) {
  std::vector<double> odometry, pidloc, search, backend;
  double longest = 0.0;
  for (const FusionFrame& f : frames) {
    odometry.push_back(f.odometry_ms);
    backend.push_back(f.backend_ms);
    if (f.fix && f.fix->measured) pidloc.push_back(f.pidloc_ms);
    if (f.search) search.push_back(f.pidloc_ms);
    longest = std::max(longest, f.pidloc_ms);
  }
  return {{"odometry_ms", statistics(odometry)},
          {"pidloc_ms", statistics(pidloc)},
          {"search_ms", statistics(search)},
          {"longest_pidloc_stall_ms", longest},
          {"backend_ms", statistics(backend)},
          {"wall_s", wall_seconds},
          {"frames_per_second", wall_seconds > 0 ? double(frames.size()) / wall_seconds : 0.0}};
}

nlohmann::json relocalizationToJson(const std::vector<FusionFrame>& frames,
                                    const std::vector<Pose3>& truth,
                                    const RelocalizationConfig& config) {
  const std::vector<double> distance = eval::travelledDistances(truth);
  nlohmann::json losses = nlohmann::json::array(), recoveries = nlohmann::json::array(),
                 overrules = nlohmann::json::array(), reanchors = nlohmann::json::array();
  std::size_t searches = 0, searches_along = 0, searches_lookalike = 0, searches_since_loss = 0,
              frames_lost = 0;
  double lost_at_m = 0.0;
  // A search counts when it found something (else it gave the window nothing).
  const auto complete = [&](const FusionFrame& f) { return f.search && f.search->found; };
  for (const FusionFrame& f : frames) {
    if (f.index >= truth.size()) break;
    if (complete(f)) {
      ++searches;
      ++searches_since_loss;
      searches_along += f.search->found->along_observed;
      searches_lookalike += f.search->lookalike();
      if (f.search->overruled) {
        overrules.push_back(
            {{"frame", f.index},
             {"distance_m", distance[f.index]},
             {"mass", f.search->grid->mass},
             {"error_before_m",
              (f.search->start.translation() - truth[f.index].translation().head<2>()).norm()},
             {"grid_error_m",
              (f.search->grid->pose.translation() - truth[f.index].translation().head<2>())
                  .norm()}});
      }
    }
    frames_lost += f.lost;
    const double error =
        (f.online_pose.translation() - truth[f.index].translation()).head<2>().norm();
    for (const LockEvent& event : f.lock_events) {
      nlohmann::json entry = {{"frame", f.index},
                              {"distance_m", distance[f.index]},
                              {"reason", event.reason},
                              {"error_m", error}};
      if (event.kind == LockEvent::Kind::kReanchored) {
        entry["error_before_m"] =
            f.fix ? (f.fix->predicted.translation() - truth[f.index].translation().head<2>()).norm()
                  : 0.0;
        reanchors.push_back(entry);
      } else if (event.kind == LockEvent::Kind::kLost) {
        lost_at_m = distance[f.index];
        searches_since_loss = complete(f);
        losses.push_back(entry);
      } else {
        entry["lost_for_m"] = distance[f.index] - lost_at_m;
        entry["searches"] = searches_since_loss;
        recoveries.push_back(entry);
      }
    }
  }
  return {{"enabled", config.enabled},
          {"searches", searches},
          {"searches_along_observed", searches_along},
          {"searches_lookalike", searches_lookalike},
          {"grid_overrules", overrules},
          {"reanchors", reanchors},
          {"frames_lost", frames_lost},
          {"losses", losses},
          {"recoveries", recoveries}};
}

nlohmann::json onlineConsistencyToJson(const std::vector<FusionFrame>& frames,
                                       const std::vector<Pose3>& truth) {
  constexpr double kChiSquare3At95 = 7.814727903;
  std::vector<double> nees;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();  // along, across, yaw
  for (const FusionFrame& f : frames) {
    if (f.index >= truth.size()) break;
    const Pose2 t = toPose2(truth[f.index]);
    const Eigen::Vector3d e = planarError(toPose2(f.online_pose), t);
    const Eigen::Matrix3d P = planarCovariance(f.online_covariance);
    const std::optional<double> frame_nees = neesOf(e, P);
    if (!frame_nees) continue;
    nees.push_back(*frame_nees);
    // Each axis alone, in the true heading's frame: which one makes the total what it is.
    const Eigen::Matrix3d to_heading = toHeadingFrame(t.yaw);
    const Eigen::Vector3d ev = to_heading * e;
    const Eigen::Matrix3d Pv = to_heading * P * to_heading.transpose();
    axis_sum += ev.cwiseAbs2().cwiseQuotient(Pv.diagonal());
  }
  if (nees.empty()) {
    return {{"frames", 0},
            {"nees_mean", nullptr},
            {"nees_median", nullptr},
            {"coverage_95", nullptr},
            {"nees_along_mean", nullptr},
            {"nees_across_mean", nullptr},
            {"nees_yaw_mean", nullptr}};
  }
  const double n = double(nees.size());
  const double mean = std::accumulate(nees.begin(), nees.end(), 0.0) / n;
  const double inside = double(
      std::count_if(nees.begin(), nees.end(), [&](double x) { return x <= kChiSquare3At95; }));
  return {{"frames", nees.size()},
          {"nees_mean", mean},
          {"nees_median", median(nees)},
          {"coverage_95", inside / n},
          {"nees_along_mean", axis_sum(0) / n},
          {"nees_across_mean", axis_sum(1) / n},
          {"nees_yaw_mean", axis_sum(2) / n}};
}

nlohmann::json odometryConsistencyToJson(const std::vector<FusionFrame>& frames,
                                         const std::vector<Pose3>& truth) {
  const std::size_t n = std::min(frames.size(), truth.size());
  nlohmann::json out = nlohmann::json::array();
  const auto mean = [](const std::vector<double>& v) {
    return v.empty() ? nlohmann::json()
                     : nlohmann::json(std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()));
  };
  const auto add = [](std::optional<double> value, std::vector<double>* out) {
    if (value) out->push_back(*value);
  };
  for (const std::size_t length : {1, 10, 100}) {
    std::vector<double> nees, rotation_nees, yaw_nees;
    for (std::size_t start = 0; start + length < n; start += length) {
      PoseWithCovariance chained;  // from frame `start` to `start + length`
      for (std::size_t k = start + 1; k <= start + length; ++k) {
        const Pose3 motion = frames[k - 1].odometry_pose.inverse() * frames[k].odometry_pose;
        chained = compose(chained, {motion, frames[k].odometry_covariance});
      }
      const Pose3 true_motion = truth[start].inverse() * truth[start + length];
      add(neesOf(chained.pose.translation() - true_motion.translation(),
                 chained.covariance.topLeftCorner<3, 3>()),
          &nees);
      // lie.h's tangent perturbs the rotation on the right: R = R_true Exp(d_theta).
      const Eigen::Vector3d rotation_error =
          logSO3(true_motion.linear().transpose() * chained.pose.linear());
      add(neesOf(rotation_error, chained.covariance.bottomRightCorner<3, 3>()), &rotation_nees);
      // The rotation about the vehicle's up axis alone: the heading, which the fusion needs most.
      if (chained.covariance(5, 5) > 0.0) {
        yaw_nees.push_back(rotation_error.z() * rotation_error.z() / chained.covariance(5, 5));
      }
    }
    nlohmann::json stretch = {{"frames", length}, {"stretches", nees.size()}};
    stretch["translation_nees_mean"] = mean(nees);
    stretch["translation_nees_median"] =
        nees.empty() ? nlohmann::json() : nlohmann::json(median(nees));
    stretch["rotation_nees_mean"] = mean(rotation_nees);
    stretch["yaw_nees_mean"] = mean(yaw_nees);
    out.push_back(stretch);
  }
  return out;
}

std::string onlineCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth) {
  const double deg = 180.0 / M_PI;
  std::string csv = "frame,time,x,y,yaw_deg,sigma_x,sigma_y,sigma_yaw_deg";
  if (truth) csv += ",error_along_m,error_across_m,error_yaw_deg,nees";
  csv += "\n";
  for (const FusionFrame& f : frames) {
    const Pose2 estimate = toPose2(f.online_pose);
    const Eigen::Matrix3d P = planarCovariance(f.online_covariance);
    const Eigen::Vector3d sigma = P.diagonal().cwiseMax(0.0).cwiseSqrt();
    csv += fmt::format("{},{:.6f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f}", f.index, f.time,
                       estimate.x, estimate.y, estimate.yaw * deg, sigma.x(), sigma.y(),
                       sigma.z() * deg);
    if (truth) {
      if (f.index < truth->size()) {
        const Pose2 t = toPose2((*truth)[f.index]);
        const Eigen::Vector3d e = planarError(estimate, t);
        const Eigen::Vector3d ev = toHeadingFrame(t.yaw) * e;
        csv += fmt::format(",{:.3f},{:.3f},{:.4f},", ev.x(), ev.y(), e.z() * deg);
        if (const std::optional<double> nees = neesOf(e, P)) csv += fmt::format("{:.4f}", *nees);
      } else {
        csv += ",,,,";
      }
    }
    csv += "\n";
  }
  return csv;
}

std::string searchesCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth,
                        int probes, int passes) {
  const double deg = 180.0 / M_PI;
  std::string csv =
      "frame,time,start_x,start_y,start_yaw_deg,found_x,found_y,found_yaw_deg,along_observed,"
      "agreeing,along_spread_m";
  for (int p = 1; p <= probes; ++p)
    csv += fmt::format(",probe{0}_x,probe{0}_y,probe{0}_yaw_deg", p);
  csv +=
      ",lookalike_log_odds,grid_x,grid_y,"
      "grid_yaw_deg,grid_sigma_x,grid_sigma_y,grid_mass,grid_window_mahalanobis_squared,"
      "grid_overruled,decision,gap";
  if (truth) {
    csv +=
        ",start_error_m,start_yaw_error_deg,found_error_m,found_yaw_error_deg,"
        "start_along_error_m,start_across_error_m,found_along_error_m,found_across_error_m,"
        "grid_error_m";
  }
  csv += "\n";
  const auto pose = [&](const Pose2& p) {
    return fmt::format(",{:.3f},{:.3f},{:.3f}", p.x, p.y, p.yaw * deg);
  };
  for (const FusionFrame& f : frames) {
    if (!f.search) continue;
    const SearchAttempt& s = *f.search;
    csv += fmt::format("{},{:.6f}", f.index, f.time) + pose(s.start);
    if (s.found) {
      csv += pose(s.found->pose) + fmt::format(",{},{},{:.3f}", int(s.found->along_observed),
                                               s.found->agreeing, s.found->along_spread_m);
    } else {
      csv += ",,,,,,";
    }
    for (int p = 0; p < probes; ++p) {
      const bool complete = p < int(s.probes.size()) && int(s.probes[p].passes.size()) == passes;
      csv += complete ? pose(s.probes[p].passes.back()) : std::string(",,,");
    }
    csv += std::isfinite(s.lookalike_log_odds) ? fmt::format(",{:.2f}", s.lookalike_log_odds)
                                               : std::string(",");
    csv += s.grid
               ? pose(s.grid->pose) + fmt::format(",{:.3f},{:.3f},{:.4f},{:.2f},{}",
                                                  std::sqrt(s.grid->covariance(0, 0)),
                                                  std::sqrt(s.grid->covariance(1, 1)), s.grid->mass,
                                                  s.grid_mahalanobis_squared, int(s.overruled))
               : std::string(",,,,,,,,");
    // Overruled, the decision is the grid estimate's, which the window took instead.
    const char* decision =
        s.lookalike() && !s.overruled ? "rejected_as_lookalike" : decisionName(s.decision);
    csv += fmt::format(",{},{}", decision, gapName(f.gap));
    if (truth && f.index < truth->size()) {
      const Pose2 t = toPose2((*truth)[f.index]);
      auto errors = [&](const Pose2& p) {
        return fmt::format(",{:.3f},{:.3f}", (p.translation() - t.translation()).norm(),
                           std::abs(wrapAngle(p.yaw - t.yaw)) * deg);
      };
      auto axes = [&](const Pose2& p) {
        const Eigen::Vector3d e = toHeadingFrame(t.yaw) * planarError(p, t);
        return fmt::format(",{:.3f},{:.3f}", e.x(), e.y());
      };
      csv += errors(s.start) + (s.found ? errors(s.found->pose) : std::string(",,"));
      csv += axes(s.start) + (s.found ? axes(s.found->pose) : std::string(",,"));
      csv += s.grid ? fmt::format(",{:.3f}", (s.grid->pose.translation() - t.translation()).norm())
                    : std::string(",");
    }
    csv += "\n";
  }
  return csv;
}

std::string fixesCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth) {
  std::string csv =
      "frame,time,predicted_x,predicted_y,predicted_yaw_deg,measured_x,measured_y,"
      "measured_yaw_deg,sigma_x,sigma_y,sigma_yaw_deg,decision,mahalanobis_squared,gap,"
      "factor_x,factor_y,factor_yaw_deg,factor_sigma_x,factor_sigma_y,factor_sigma_yaw_deg";
  if (truth)
    csv += ",true_x,true_y,true_yaw_deg,predicted_error_m,measured_error_m,measured_yaw_error_deg";
  csv += "\n";
  const double deg = 180.0 / M_PI;
  for (const FusionFrame& f : frames) {
    if (!f.fix) continue;
    const FixAttempt& x = *f.fix;
    csv += fmt::format("{},{:.6f},{:.3f},{:.3f},{:.3f}", f.index, f.time, x.predicted.x,
                       x.predicted.y, x.predicted.yaw * deg);
    if (x.measured) {
      csv += fmt::format(",{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}", x.measured->x, x.measured->y,
                         x.measured->yaw * deg, std::sqrt(x.covariance(0, 0)),
                         std::sqrt(x.covariance(1, 1)), std::sqrt(x.covariance(2, 2)) * deg);
    } else {
      csv += ",,,,,,";
    }
    csv += fmt::format(",{},{:.3f},{}", decisionName(x.decision), x.mahalanobis_squared,
                       gapName(f.gap));
    // The factor the window got: the fix with its echo of the prediction taken out.
    if (x.factor) {
      const Eigen::Matrix3d& c = x.factor->covariance;
      csv += fmt::format(",{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}", x.factor->pose.x,
                         x.factor->pose.y, x.factor->pose.yaw * deg, std::sqrt(c(0, 0)),
                         std::sqrt(c(1, 1)), std::sqrt(c(2, 2)) * deg);
    } else {
      csv += ",,,,,,";
    }
    if (truth && f.index < truth->size()) {
      const Pose2 t = toPose2((*truth)[f.index]);
      csv += fmt::format(",{:.3f},{:.3f},{:.3f},{:.3f}", t.x, t.y, t.yaw * deg,
                         (x.predicted.translation() - t.translation()).norm());
      if (x.measured) {
        csv += fmt::format(",{:.3f},{:.3f}", (x.measured->translation() - t.translation()).norm(),
                           std::abs(wrapAngle(x.measured->yaw - t.yaw)) * deg);
      } else {
        csv += ",,";
      }
    }
    csv += "\n";
  }
  return csv;
}

std::string gravityCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth) {
  std::string csv = "frame,time,up_x,up_y,up_z,magnitude,decision";
  if (truth) csv += ",tilt_error_deg,online_tilt_error_deg";
  csv += "\n";
  for (const FusionFrame& f : frames) {
    if (!f.gravity) continue;
    const GravityReading& g = *f.gravity;
    csv += fmt::format("{},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{}", f.index, f.time, g.up.x(),
                       g.up.y(), g.up.z(), g.magnitude,
                       g.accepted ? decisionName(f.gravity_decision) : "discarded");
    if (truth && f.index < truth->size()) {
      const Eigen::Vector3d up = upInBody((*truth)[f.index].linear());
      csv += fmt::format(",{:.3f},{:.3f}", degreesBetween(g.up, up),
                         degreesBetween(upInBody(f.online_pose.linear()), up));
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace pidloc
