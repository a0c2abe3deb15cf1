#include "pidloc/pipeline/fusion_config.h"

#include <Eigen/Geometry>
#include <cmath>

#include "pidloc/frontend/odometry/odometry_config.h"

namespace pidloc {
namespace {
// The fixes' robust loss: kind and threshold in whitened units (GTSAM's definitions).
MEstimator readLoss(ConfigSection s, const MEstimator& fallback) {
  const char* names[] = {"none", "huber", "cauchy", "tukey"};
  const std::string kind =
      s.text("absolute_loss", names[int(fallback.kind())], {"none", "huber", "cauchy", "tukey"});
  const double k = s.number("absolute_loss_threshold", fallback.threshold(), 0.0, 100.0);
  if (kind == "none") return MEstimator::none();
  if (kind == "cauchy") return MEstimator::cauchy(k);
  if (kind == "tukey") return MEstimator::tukey(k);
  return MEstimator::huber(k);
}
constexpr double kDegree = M_PI / 180.0;
}  // namespace

Pose3 initialFixPose(const Pose3& true_pose, const InitialFixConfig& c) {
  Pose3 pose = true_pose;
  pose.translation() += Eigen::Vector3d(c.error_x_m, c.error_y_m, 0.0);
  pose.linear() =
      Eigen::AngleAxisd(c.error_yaw_deg * kDegree, Eigen::Vector3d::UnitZ()) * true_pose.linear();
  return pose;
}

Matrix6d initialFixCovariance(const InitialFixConfig& c) {
  Vector6d sigma;
  const double tilt = c.sigma_roll_pitch_deg * kDegree;
  sigma << c.sigma_xy_m, c.sigma_xy_m, c.sigma_z_m, tilt, tilt, c.sigma_yaw_deg * kDegree;
  // The rotation part of lie.h's tangent is body-frame; for a vehicle that is nearly level,
  // body roll/pitch/yaw are the map's, close enough for a prior this loose.
  return sigma.cwiseAbs2().asDiagonal();
}

FusionConfig readFusionConfig(ConfigSection root, const FusionConfig& defaults) {
  FusionConfig c = defaults;
  c.odometry = odometry::readOdometryConfig(root.section("odometry"), c.odometry);

  ConfigSection s = root.section("smoother");
  SmootherConfig& w = c.smoother;
  w.window.window_size = int(s.integer("window_size", w.window.window_size, 1, 10000));
  w.keyframe_distance_m = s.number("keyframe_distance_m", w.keyframe_distance_m, 0.0, 1000.0);
  w.keyframe_angle_deg = s.number("keyframe_angle_deg", w.keyframe_angle_deg, 0.0, 180.0);
  w.absolute_loss = readLoss(s, w.absolute_loss);
  w.gate_confidence = s.number("gate_confidence", w.gate_confidence, 0.0, 0.999999);
  w.max_consecutive_rejections =
      int(s.integer("max_consecutive_rejections", w.max_consecutive_rejections, 1, 1000000));
  w.max_consecutive_gravity_rejections = int(s.integer(
      "max_consecutive_gravity_rejections", w.max_consecutive_gravity_rejections, 0, 1000000));
  w.max_consecutive_height_rejections = int(s.integer(
      "max_consecutive_height_rejections", w.max_consecutive_height_rejections, 0, 1000000));
  w.window.max_iterations = int(s.integer("max_iterations", w.window.max_iterations, 1, 1000));

  ConfigSection l = root.section("localization");
  LocalizationConfig& p = c.localization;
  p.model = l.text("model", p.model);
  p.interval_m = l.number("interval_m", p.interval_m, 0.0, 1e6);
  p.threads = int(l.integer("threads", p.threads, 1, 1024));
  p.max_nodata_fraction = l.number("max_nodata_fraction", p.max_nodata_fraction, 0.0, 1.0);
  p.floor_sigma_xy_m = l.number("floor_sigma_xy_m", p.floor_sigma_xy_m, 0.0, 100.0);
  p.floor_sigma_yaw_deg = l.number("floor_sigma_yaw_deg", p.floor_sigma_yaw_deg, 0.0, 90.0);
  FixErrorModel& fe = p.fix_errors;
  // A slope of 1 would be a fix that only repeats its prediction: no measurement at all.
  fe.echo_slope_xy = l.number("echo_slope_xy", fe.echo_slope_xy, 0.0, 0.95);
  fe.echo_slope_yaw = l.number("echo_slope_yaw", fe.echo_slope_yaw, 0.0, 0.95);
  fe.covariance_inflation = l.number("covariance_inflation", fe.covariance_inflation, 1.0, 1e4);

  ConfigSection f = root.section("initial_fix");
  InitialFixConfig& i = c.initial_fix;
  i.error_x_m = f.number("error_x_m", i.error_x_m, -1000.0, 1000.0);
  i.error_y_m = f.number("error_y_m", i.error_y_m, -1000.0, 1000.0);
  i.error_yaw_deg = f.number("error_yaw_deg", i.error_yaw_deg, -180.0, 180.0);
  i.sigma_xy_m = f.number("sigma_xy_m", i.sigma_xy_m, 1e-3, 1000.0);
  i.sigma_yaw_deg = f.number("sigma_yaw_deg", i.sigma_yaw_deg, 1e-3, 180.0);
  i.sigma_z_m = f.number("sigma_z_m", i.sigma_z_m, 1e-3, 1000.0);
  i.sigma_roll_pitch_deg = f.number("sigma_roll_pitch_deg", i.sigma_roll_pitch_deg, 1e-3, 90.0);
  i.use_velocity = f.flag("use_velocity", i.use_velocity);

  ConfigSection o = root.section("odometry_fault");
  OdometryFaultConfig& of = c.odometry_fault;
  of.first_frame = o.integer("first_frame", of.first_frame, 0, 100000000);
  of.frames = int(o.integer("frames", of.frames, 0, 100000000));
  of.along_m = o.number("along_m", of.along_m, -100.0, 100.0);

  ConfigSection k = root.section("odometry_check");
  OdometryCheckConfig& oc = c.odometry_check;
  oc.enabled = k.flag("enabled", oc.enabled);
  oc.acceleration_sigma = k.number("acceleration_sigma", oc.acceleration_sigma, 1e-3, 100.0);
  oc.gate_confidence = k.number("gate_confidence", oc.gate_confidence, 0.5, 0.9999999);
  oc.initial_velocity_sigma =
      k.number("initial_velocity_sigma", oc.initial_velocity_sigma, 1e-3, 100.0);
  oc.max_rejections_in_row =
      int(k.integer("max_rejections_in_row", oc.max_rejections_in_row, 1, 1000000));

  ConfigSection g = root.section("gravity");
  GravityConfig& a = c.gravity;
  a.enabled = g.flag("enabled", a.enabled);
  a.window_s = g.number("window_s", a.window_s, 0.05, 60.0);
  a.sigma_deg = g.number("sigma_deg", a.sigma_deg, 1e-3, 90.0);
  a.max_magnitude_error = g.number("max_magnitude_error", a.max_magnitude_error, 1e-3, 9.0);

  ConfigSection h = root.section("elevation");
  ElevationConfig& e = c.elevation;
  e.enabled = h.flag("enabled", e.enabled);
  e.interval_m = h.number("interval_m", e.interval_m, 0.0, 1e6);
  e.body_height_m = h.number("body_height_m", e.body_height_m, -10.0, 10.0);
  e.sigma_m = h.number("sigma_m", e.sigma_m, 1e-3, 100.0);
  e.height_offset_m = h.number("height_offset_m", e.height_offset_m, -1000.0, 1000.0);

  ConfigSection tg = root.section("time_gap");
  TimeGapConfig& gap = c.time_gap;
  gap.max_periods = tg.number("max_periods", gap.max_periods, 1.5, 1e6);
  gap.max_speed_m_s = tg.number("max_speed_m_s", gap.max_speed_m_s, 0.1, 1000.0);
  gap.max_yaw_rate_deg_s = tg.number("max_yaw_rate_deg_s", gap.max_yaw_rate_deg_s, 0.1, 3600.0);

  ConfigSection r = root.section("relocalization");
  RelocalizationConfig& q = c.relocalization;
  q.enabled = r.flag("enabled", q.enabled);
  q.model = r.text("model", q.model);
  q.capture_sigma_xy_m = r.number("capture_sigma_xy_m", q.capture_sigma_xy_m, 1e-3, 1e4);
  q.capture_sigma_yaw_deg = r.number("capture_sigma_yaw_deg", q.capture_sigma_yaw_deg, 1e-3, 180.0);
  q.lost_after_rejections =
      int(r.integer("lost_after_rejections", q.lost_after_rejections, 1, 1000000));
  q.reanchor = r.flag("reanchor", q.reanchor);
  q.search_interval_m = r.number("search_interval_m", q.search_interval_m, 0.1, 1e4);
  q.probes = int(r.integer("probes", q.probes, 1, 15));
  q.probe_spacing_m = r.number("probe_spacing_m", q.probe_spacing_m, 0.0, 100.0);
  q.passes = int(r.integer("passes", q.passes, 1, 10));
  q.agree_probes = int(r.integer("agree_probes", q.agree_probes, 2, 15));
  q.agree_along_m = r.number("agree_along_m", q.agree_along_m, 0.0, 100.0);
  q.search_sigma_cross_m = r.number("search_sigma_cross_m", q.search_sigma_cross_m, 1e-3, 1e4);
  q.search_sigma_along_m = r.number("search_sigma_along_m", q.search_sigma_along_m, 1e-3, 1e4);
  q.search_sigma_along_unobserved_m =
      r.number("search_sigma_along_unobserved_m", q.search_sigma_along_unobserved_m, 1e-3, 1e6);
  q.search_sigma_yaw_deg = r.number("search_sigma_yaw_deg", q.search_sigma_yaw_deg, 1e-3, 180.0);
  q.lookalike_core_sigma_m =
      r.number("lookalike_core_sigma_m", q.lookalike_core_sigma_m, 1e-3, 1e4);
  q.lookalike_sigma_m = r.number("lookalike_sigma_m", q.lookalike_sigma_m, 1e-3, 1e4);
  q.lookalike_weight = r.number("lookalike_weight", q.lookalike_weight, 0.0, 0.999);
  q.agree_searches = int(r.integer("agree_searches", q.agree_searches, 1, 100));
  ConfigSection rg = r.section("grid");
  HypothesisGridConfig& grid = q.grid;
  grid.enabled = rg.flag("enabled", grid.enabled);
  grid.cell_m = rg.number("cell_m", grid.cell_m, 0.05, 10.0);
  grid.cell_yaw_deg = rg.number("cell_yaw_deg", grid.cell_yaw_deg, 0.01, 10.0);
  grid.extent_sigmas = rg.number("extent_sigmas", grid.extent_sigmas, 0.5, 10.0);
  grid.min_extent_m = rg.number("min_extent_m", grid.min_extent_m, 0.0, 500.0);
  grid.max_extent_m = rg.number("max_extent_m", grid.max_extent_m, grid.min_extent_m, 500.0);
  grid.min_extent_yaw_deg = rg.number("min_extent_yaw_deg", grid.min_extent_yaw_deg, 0.0, 90.0);
  grid.max_extent_yaw_deg =
      rg.number("max_extent_yaw_deg", grid.max_extent_yaw_deg, grid.min_extent_yaw_deg, 90.0);
  grid.odometry_drift = rg.number("odometry_drift", grid.odometry_drift, 0.0, 1.0);
  grid.confidence = rg.number("confidence", grid.confidence, 0.5, 1.0);
  grid.min_searches = int(rg.integer("min_searches", grid.min_searches, 1, 1000));
  grid.component_m = rg.number("component_m", grid.component_m, 0.1, 100.0);
  grid.component_yaw_deg = rg.number("component_yaw_deg", grid.component_yaw_deg, 0.01, 90.0);
  grid.overrule_gate_confidence =
      rg.number("overrule_gate_confidence", grid.overrule_gate_confidence, 0.5, 0.999999);
  return c;
}

}  // namespace pidloc
