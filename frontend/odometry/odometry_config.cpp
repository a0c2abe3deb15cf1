#include "pidloc/frontend/odometry/odometry_config.h"

#include <stdexcept>

#include "pidloc/io/data_error.h"

namespace pidloc::odometry {

LidarOdometryConfig readOdometryConfig(ConfigSection s, const LidarOdometryConfig& defaults) {
  LidarOdometryConfig c = defaults;
  c.max_range = s.number("max_range", c.max_range, 1.0, 1000.0);
  c.min_range = s.number("min_range", c.min_range, 0.0, 1000.0);
  c.voxel_size = s.number("voxel_size", c.voxel_size, 0.01, 100.0);
  c.max_points_per_voxel =
      static_cast<int>(s.integer("max_points_per_voxel", c.max_points_per_voxel, 1, 1000));
  c.deskew = s.flag("deskew", c.deskew);
  c.scan_period = s.number("scan_period", c.scan_period, 1e-3, 10.0);
  c.initial_threshold = s.number("initial_threshold", c.initial_threshold, 1e-3, 100.0);
  c.min_motion = s.number("min_motion", c.min_motion, 0.0, 100.0);

  ConfigSection r = s.section("registration");
  c.registration.max_iterations =
      static_cast<int>(r.integer("max_iterations", c.registration.max_iterations, 1, 100000));
  c.registration.convergence_threshold =
      r.number("convergence_threshold", c.registration.convergence_threshold, 1e-12, 1.0);
  c.registration.max_threads =
      static_cast<int>(r.integer("max_threads", c.registration.max_threads, 0, 1024));

  ConfigSection h = s.section("health");
  c.min_points = static_cast<std::size_t>(
      h.integer("min_points", static_cast<long long>(c.min_points), 3, 100000000));
  c.min_correspondences = static_cast<std::size_t>(h.integer(
      "min_correspondences", static_cast<long long>(c.min_correspondences), 3, 100000000));
  c.degenerate_ratio = h.number("degenerate_ratio", c.degenerate_ratio, 0.0, 0.999);
  c.max_consecutive_failures = static_cast<int>(
      h.integer("max_consecutive_failures", c.max_consecutive_failures, 1, 1000000));

  ConfigSection v = s.section("covariance");
  c.plane_sigma_scale = v.number("plane_sigma_scale", c.plane_sigma_scale, 1e-3, 1e3);
  c.prediction_sigma_translation =
      v.number("prediction_sigma_translation", c.prediction_sigma_translation, 1e-4, 100.0);
  c.remap_information_ratio =
      v.number("remap_information_ratio", c.remap_information_ratio, 0.0, 1e6);
  c.prediction_sigma_rotation_deg =
      v.number("prediction_sigma_rotation_deg", c.prediction_sigma_rotation_deg, 1e-4, 180.0);
  c.floor_sigma_translation =
      v.number("floor_sigma_translation", c.floor_sigma_translation, 1e-9, 100.0);
  c.floor_sigma_rotation_deg =
      v.number("floor_sigma_rotation_deg", c.floor_sigma_rotation_deg, 1e-9, 180.0);
  c.floor_sigma_yaw_deg = v.number("floor_sigma_yaw_deg", c.floor_sigma_yaw_deg, 1e-9, 180.0);
  c.failed_sigma_translation =
      v.number("failed_sigma_translation", c.failed_sigma_translation, 1e-9, 1e6);
  c.failed_sigma_rotation_deg =
      v.number("failed_sigma_rotation_deg", c.failed_sigma_rotation_deg, 1e-9, 180.0);

  // Ranges of single keys are checked above; what spans keys (min_range < max_range) here.
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw DataError("odometry configuration", "", "consistent values", e.what());
  }
  return c;
}

}  // namespace pidloc::odometry
