#pragma once
// GravityEstimator: the up direction in the vehicle frame from the accelerometers, with the
// vehicle's own acceleration taken out through LiDAR odometry's positions. No GNSS: this is
// what holds roll and pitch (GravityFactor) when only odometry and the satellite fixes remain.
//
// An accelerometer reads the specific force f_k = R_k^T (a_k + g e_z) (KITTI's OXTS ax, ay,
// az: +9.81 upwards at rest). Taken alone, f_k / |f_k| is off by atan(|a| / g): 5-20 degrees
// in a car's turns and stops. Over a window of frames 0..n-1, in the coordinates of the newest
// frame (rotations C_k and positions P_k chained from the odometry's motions, C_{n-1} = I,
// P_{n-1} = 0), the accelerations are a_k = C_k f_k - gamma, with gamma = g u the unknown
// gravity vector (u: the map's up axis in the newest frame). Integrated twice (discretely:
// V_{k+1/2} = V_{k-1/2} + C_k f_k w_k, S_{k+1} = S_k + V_{k+1/2} h_{k+1}, w_k = (t_{k+1} -
// t_{k-1}) / 2, h_k = t_k - t_{k-1}, and G_k the same recursion for a unit input),
//   P_k = p_0 + v_0 tau_k + S_k - gamma G_k,   tau_k = t_k - t_0.
// That is linear in (p_0, v_0, gamma): per axis, a least-squares fit of P_k - S_k on
// [1, tau_k, -G_k] (VINS-Mono's visual-inertial alignment, with LiDAR positions). Fitting the
// curvature of many positions, rather than differencing two velocities, keeps the odometry's
// frame-to-frame jitter out: with sigma_p per position over N frames and T seconds, the
// acceleration error is about 2 sigma_p sqrt(180 / N) / T^2 (0.05 m, 40 frames, 4 s: 0.013 m/s^2,
// 0.08 degrees).
//
// Windows do not overlap (each measurement's errors are its own), so one measurement comes
// every window_s. A failed odometry frame restarts the window; a result whose magnitude
// |gamma| is not g within max_magnitude_error is discarded (a failed registration, a jolt, a
// bad packet).

#include <deque>
#include <optional>

#include "pidloc/geometry/pose.h"

namespace pidloc {

struct GravityConfig {
  bool enabled = true;
  double window_s = 4.0;             // accelerometer and odometry time fitted per measurement
  double sigma_deg = 0.5;            // 1-sigma tilt error claimed for a measurement
  double max_magnitude_error = 0.3;  // m/s^2; a fit whose |gravity| is further from g is dropped
};

struct GravityReading {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // unit, vehicle frame of the newest frame
  double magnitude = 0.0;                         // |gamma|, m/s^2
  bool accepted = false;                          // magnitude within max_magnitude_error of g
};

class GravityEstimator {
 public:
  static constexpr double kStandardGravity = 9.80665;  // m/s^2

  // Throws std::invalid_argument unless window_s, sigma_deg and max_magnitude_error are > 0.
  explicit GravityEstimator(const GravityConfig& config = {});

  // Frame k: its time, the accelerometer's specific force (vehicle frame, m/s^2), the vehicle
  // motion from the previous frame M_k = T_{k-1}^-1 T_k, and whether odometry registered it.
  // Returns a reading when this frame closes a window. The first frame's motion is ignored.
  std::optional<GravityReading> addFrame(double time, const Eigen::Vector3d& specific_force,
                                         const Pose3& motion, bool motion_valid);

 private:
  struct Sample {
    double time = 0.0;
    Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();
    Pose3 motion = Pose3::Identity();  // from the previous sample
  };
  GravityReading fit() const;

  GravityConfig config_;
  std::deque<Sample> samples_;  // the window, oldest first
};

}  // namespace pidloc
