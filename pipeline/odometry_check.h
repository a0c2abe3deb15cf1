#pragma once
// OdometryCheck: each frame's LiDAR odometry against the accelerometers, so that a burst of
// over-tracking (KITTI 02's frames 929-935: about 0.3 m per frame too far, with the odometry's
// usual confidence) or an under-tracked start-up is caught before the window absorbs it.
//
// Why the accelerometers. A satellite fix cannot catch an error along the road: the tracker's
// fix echoes a prediction that is off along the road, and it passes the gate (without this
// check, a burst of 7 x 1.5 m is absorbed whole, 10.3 m, and never corrected). The car's own
// physics can: 0.3 m per frame too far at 10 Hz is a speed 3 m/s too high, reached within one
// frame, 30 m/s^2 of acceleration that the accelerometers did not feel.
//
// The filter. State: the vehicle's velocity v at the previous frame, in that frame's vehicle
// axes, with covariance P. The accelerometer reads the specific force f = R^T (a + g e_z), so the
// acceleration in the vehicle's axes is a = f - g u, with u the map's up axis in those axes
// (from the window's orientation). Over the frame interval dt, from frame k-1's axes, with the
// vehicle's motion M = (R, t) and the two readings f_{k-1}, f_k:
//   a_bar = (f_{k-1} + R f_k) / 2 - g u_{k-1}               (the interval's mean acceleration)
//   m     = v + a_bar dt / 2,   P_m = P + s^2 (dt / 2)^2 I  (the mean velocity over it)
// where s is the acceleration's 1 sigma per axis (noise, vibration, the tilt's error, the
// rotation's and the readings' timing within a frame). The odometry measures the same mean
// velocity, w = t / dt, with covariance W = Sigma_t / dt^2 (its translation block). The
// innovation nu = w - m, S = P_m + W, is tested against chi-square(3) at gate_confidence:
//  - consistent: a Kalman update of m (K = P_m S^-1, m += K nu, P_m = (I - K) P_m), and the
//    odometry's motion stands;
//  - inconsistent: the frame's translation is the filter's, t = m dt with covariance P_m dt^2
//    (the rotation, and its covariance, stay the odometry's), and the frame is reported.
// Then v = R^T (m + a_bar dt / 2), P = R^T (P_m + s^2 (dt / 2)^2 I) R for the next frame.
// The filter's own doubt grows by only s^2 dt^2 / 2 a frame (0.11 m/s after a second), so a
// filter that is wrong (a start velocity that was not the car's) would reject good odometry for
// a long time. So, as the smoother's gate does, after max_rejections_in_row frames in a row the
// filter is the one taken to be wrong: it restarts from the odometry's velocity, with the
// odometry's covariance, and that frame stands. A burst longer than that is absorbed.
//
// Frames the odometry failed (the constant-velocity prediction) or that restarted its map are
// not measurements: the filter predicts through them, and their motion stays the odometry's.

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

struct OdometryCheckConfig {
  bool enabled = true;
  double acceleration_sigma = 0.5;      // m/s^2, s above
  double gate_confidence = 0.9999;      // chi-square(3) probability a consistent frame passes
  double initial_velocity_sigma = 0.1;  // m/s, of the start fix's velocity when it gives one
  int max_rejections_in_row = 10;       // then the filter restarts from the odometry
};

struct OdometryCheckResult {
  bool checked = false;    // the frame was a measurement (not the first, not a failed one)
  bool consistent = true;  // its velocity passed the test (always true when not checked)
  bool restarted = false;  // the filter restarted from this frame's odometry (rejected too long)
  double nis = 0.0;        // nu^T S^-1 nu
  Eigen::Vector3d odometry_velocity = Eigen::Vector3d::Zero();   // w, previous frame's axes
  Eigen::Vector3d predicted_velocity = Eigen::Vector3d::Zero();  // m before the update
  Pose3 motion = Pose3::Identity();        // the motion to use: the odometry's or the filter's
  Matrix6d covariance = Matrix6d::Zero();  // its covariance (lie.h tangent)
};

class OdometryCheck {
 public:
  // Throws std::invalid_argument for sigmas <= 0 or a confidence outside (0, 1).
  explicit OdometryCheck(const OdometryCheckConfig& config = {});

  // The velocity at the first frame, in its vehicle axes, when something measured it (the
  // start fix's INS); without it the first consistent odometry frames set it.
  void setInitialVelocity(const Eigen::Vector3d& velocity);

  // Frame k: the vehicle motion M = T_{k-1}^-1 T_k and its covariance from the odometry, the
  // interval dt (s), the accelerometers' specific force at frames k-1 and k (vehicle axes,
  // m/s^2), the map's up axis in frame k-1's axes, and whether the odometry measured this
  // motion (not failed, not a map restart).
  OdometryCheckResult check(const Pose3& motion, const Matrix6d& covariance, double dt,
                            const Eigen::Vector3d& previous_force, const Eigen::Vector3d& force,
                            const Eigen::Vector3d& up, bool measured);

  const Eigen::Vector3d& velocity() const { return velocity_; }
  const Eigen::Matrix3d& velocityCovariance() const { return velocity_covariance_; }

 private:
  OdometryCheckConfig config_;
  double gate_ = 0.0;  // chi-square(3) quantile
  int rejections_in_row_ = 0;
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocity_covariance_ = Eigen::Matrix3d::Identity() * 1e4;  // unknown
};

}  // namespace pidloc
