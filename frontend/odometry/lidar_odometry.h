#pragma once
// LiDAR odometry in the KISS-ICP family (Vizzo et al., RA-L 2023): per scan, constant-velocity
// prediction, deskewing, range crop, two-level voxel downsampling, point-to-point ICP against a
// local voxel map with an adaptive threshold, map update. On top of KISS-ICP it reports what a
// factor graph needs: the relative motion since the previous scan, its 6x6 covariance, and
// flags for frames that should not be trusted.
//
//   LidarOdometry odometry;                       // KISS-ICP's KITTI defaults
//   for (std::size_t i = 0; i < sequence.size(); ++i) {
//     const OdometryFrame frame = odometry.registerFrame(sequence.scan(i), sequence.time(i));
//     // frame.pose, frame.motion, frame.covariance, frame.failed(), frame.degenerate()
//   }

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/frontend/odometry/adaptive_threshold.h"
#include "pidloc/frontend/odometry/localizability.h"
#include "pidloc/frontend/odometry/registration.h"
#include "pidloc/frontend/odometry/voxel_hash_map.h"
#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"
#include "pidloc/io/point_cloud.h"

namespace pidloc::odometry {

struct LidarOdometryConfig {
  // KISS-ICP's defaults for a 64-beam scanner with 100 m range (KITTI): voxel = max_range / 100.
  double max_range = 100.0;  // m
  double min_range = 5.0;    // m; the vehicle itself and the sensor's near blind zone
  double voxel_size = 1.0;   // m; the map's voxels; scans are sampled at 0.5x (map) and 1.5x (ICP)
  int max_points_per_voxel = 20;
  bool deskew = true;
  double scan_period = 0.1;  // s, one sweep; scales the deskew motion when frames were dropped
  // m, sigma until the vehicle has moved. KISS-ICP uses 2.0; with this kernel (see
  // registration.h) a car already at speed in the first frames was under-tracked at 2.0 on
  // simulated drives (demo drive: APE 13.8 m and KITTI t_err 2.13 % at 2.0; 4.5 m, 0.68 % at 4.0).
  double initial_threshold = 4.0;
  double min_motion = 0.1;  // m, see AdaptiveThreshold
  RegistrationConfig registration;

  // Health checks (frames that fail them fall back to the constant-velocity prediction).
  std::size_t min_points = 100;          // in the ICP source cloud, after downsampling
  std::size_t min_correspondences = 50;  // at the last ICP iteration
  // Degenerate when lambda_min / lambda_max of the point-to-plane information (localizability.h),
  // rotation expressed as arc length at the scan's RMS range (so both blocks are in metres),
  // falls below this.
  double degenerate_ratio = 1e-3;
  int max_consecutive_failures = 5;  // then the map is rebuilt from the next scan

  // Covariance. A registered frame's is the point-to-plane estimate's (localizability.h), its
  // sigmas scaled by plane_sigma_scale: the residuals are not independent (neighbouring points
  // sample the same surfaces and share the voxel discretisation), so taken as independent they
  // are over-confident by about this factor (chosen on calibration drives, see
  // configs/odometry.yaml). The floor (1-sigma per axis) is added to it for what neither sees;
  // it is the order of KISS-ICP's frame-to-frame error on KITTI.
  double plane_sigma_scale = 2.5;
  // How far a car departs from the constant-velocity prediction in one frame (1 sigma): the
  // prior that decides the directions no surface constrains (see LidarOdometry::refine).
  double prediction_sigma_translation = 0.1;   // m
  double prediction_sigma_rotation_deg = 1.0;  // deg
  // A direction is remapped (takes the point-to-plane step with the prediction) when the scan
  // knows it less than this many times better than the prediction does; elsewhere ICP's estimate
  // stands.
  double remap_information_ratio = 10.0;
  double floor_sigma_translation = 0.02;   // m
  double floor_sigma_rotation_deg = 0.05;  // deg, roll and pitch (about the LiDAR's x and y)
  double floor_sigma_yaw_deg = 0.01;       // deg, heading (about its z, up): see configs/run.yaml
  double failed_sigma_translation = 1.0;   // m; a failed frame's prediction, and the most a
                                           // registered frame's direction gets
  double failed_sigma_rotation_deg = 5.0;  // deg
};

// Throws std::invalid_argument naming the first inconsistent field.
void validate(const LidarOdometryConfig& config);

enum OdometryFlag : unsigned {
  kOdometryDegenerate = 1u,  // ICP converged but some direction is weakly constrained
  kOdometryFailed = 2u,      // no usable ICP: pose is the constant-velocity prediction
  kOdometryInitial = 4u,     // the scan started (or restarted) the map; motion is the prediction
};

struct OdometryFrame {
  std::size_t index = 0;
  Pose3 pose = Pose3::Identity();    // LiDAR pose in the frame of the first scan
  Pose3 motion = Pose3::Identity();  // previous pose^-1 * pose
  // Of `motion`, in the (d_p, d_theta) tangent space of geometry/lie.h: motion [+] delta =
  // (t + d_p, R Exp(d_theta)).
  Matrix6d covariance = Matrix6d::Identity();
  unsigned flags = 0;
  std::string reason;  // why the frame is flagged; empty otherwise

  // Diagnostics.
  std::size_t input_points = 0;    // as given
  std::size_t cropped_points = 0;  // after the range crop
  std::size_t source_points = 0;   // ICP source cloud
  std::size_t correspondences = 0;
  std::size_t planes = 0;  // correspondences on a planar neighbourhood (localizability.h)
  int iterations = 0;
  double sigma = 0.0;         // adaptive threshold used (m)
  double condition = 0.0;     // lambda_min / lambda_max, see degenerate_ratio
  double residual_rms = 0.0;  // per axis, kernel-weighted (m)

  bool failed() const { return (flags & kOdometryFailed) != 0; }
  bool degenerate() const { return (flags & kOdometryDegenerate) != 0; }
};

class LidarOdometry {
 public:
  explicit LidarOdometry(const LidarOdometryConfig& config = {});

  // `time` (seconds) is optional; with it, the prediction and deskewing scale with the actual
  // frame interval (a dropped frame doubles it), without it every interval counts as equal.
  OdometryFrame registerFrame(const PointCloud& scan, std::optional<double> time = std::nullopt);
  // `timestamps`: per point within the sweep, in [0, 1]; empty for azimuth-derived ones.
  OdometryFrame registerFrame(std::vector<Eigen::Vector3d> points,
                              std::vector<double> timestamps = {},
                              std::optional<double> time = std::nullopt);

  // Seeds the constant-velocity model before the first scans: `motion` is the LiDAR's motion
  // over `interval` seconds (e.g. from the INS that gave the start pose). Without it the first
  // registration starts from standing still, and a car already at speed in a scene that
  // constrains the along-track direction weakly (flat road, walls along it) is under-tracked
  // for its first frames: 3-7 m in all on simulated KITTI 00 starts.
  void setInitialMotion(const Pose3& motion, double interval);
  // Forgets the map and the motion model (after a time gap: the car may be anywhere): the next
  // scan starts a new map where the last pose was, flagged as a failed, restarted frame.
  void restart();

  const Pose3& pose() const { return last_pose_; }
  const VoxelHashMap& localMap() const { return map_; }
  const LidarOdometryConfig& config() const { return config_; }
  std::size_t frames() const { return frames_; }

 private:
  // registerFrame()'s steps.
  struct Prediction {
    Pose3 pose = Pose3::Identity();  // the constant-velocity prediction of the scan's pose
    double interval_ratio = 1.0;     // this frame's interval over the last one's
    bool first_scan = false;         // the scan that defines the odometry frame
  };
  struct Scan {
    std::vector<Eigen::Vector3d> map_points;  // deskewed, at 0.5 voxel: what the map takes
    std::vector<Eigen::Vector3d> source;      // at 1.5 voxel: what ICP registers
  };
  Prediction predict(std::optional<double> time, std::size_t index) const;
  Scan preprocess(std::vector<Eigen::Vector3d> points, std::vector<double> timestamps,
                  OdometryFrame* frame) const;
  void startMap(const Scan& scan, const Prediction& predicted, OdometryFrame* frame);
  // The registered pose, or none when the frame failed (fail() said why).
  std::optional<Pose3> registerScan(const Scan& scan, const Prediction& predicted,
                                    OdometryFrame* frame);
  // The frame's pose and motion; the constant-velocity model moves on (unless the first scan
  // keeps a seeded velocity).
  void finish(const Pose3& pose, std::optional<double> time, bool keep_seeded_motion,
              OdometryFrame* frame);
  double intervalRatio(std::optional<double> time) const;
  void fail(OdometryFrame* frame, std::string reason);
  struct Refined {
    Pose3 pose;
    Matrix6d covariance;  // of the motion since the previous frame
  };
  Refined refine(const Pose3& registered, const PlaneInformation& planes, const Pose3& prediction,
                 double interval_ratio, double rms_range, double* condition) const;

  LidarOdometryConfig config_;
  VoxelHashMap map_;
  AdaptiveThreshold threshold_;
  Registration registration_;
  Pose3 last_pose_ = Pose3::Identity();
  Pose3 last_motion_ = Pose3::Identity();  // constant-velocity model: motion over last_dt_
  std::optional<double> last_time_;
  double last_dt_ = 0.0;
  bool has_velocity_ = false;  // last_motion_ comes from two registered poses
  bool has_moved_ = false;
  bool map_started_ = false;  // a map existed once: an empty map now means a restart
  int consecutive_failures_ = 0;
  std::size_t frames_ = 0;
};

}  // namespace pidloc::odometry
