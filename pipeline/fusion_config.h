#pragma once
// The configuration of `pidloc run` (configs/run.yaml documents every key): plain structs with
// defaults, filled from YAML by readFusionConfig. The odometry and smoother keep their own
// structs; this file adds what the fusion itself decides.

#include <string>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/frontend/odometry/lidar_odometry.h"
#include "pidloc/io/config_reader.h"
#include "pidloc/pipeline/fix_error_model.h"
#include "pidloc/pipeline/gravity_estimator.h"
#include "pidloc/pipeline/odometry_check.h"
#include "pidloc/pipeline/relocalization.h"

namespace pidloc {

// When and how PIDLoc runs, and how its estimate becomes a factor.
struct LocalizationConfig {
  std::string model;         // checkpoint with a covariance head; empty: the shipped tracker
  double interval_m = 10.0;  // travelled distance between PIDLoc fixes (each at a keyframe)
  int threads = 1;           // LibTorch threads for inference
  double max_nodata_fraction = 0.05;  // a tile with more black/no-data pixels gives no fix
  // Floors added to every fix covariance (1 sigma): what the network cannot see, e.g. a
  // satellite image registered to the map with a small error of its own.
  double floor_sigma_xy_m = 0.1;
  double floor_sigma_yaw_deg = 0.1;
  // How each fix becomes a factor: its echo of the prediction taken out and its covariance
  // inflated for the fixes' correlation (fix_error_model.h). The echo is left in: the slopes
  // fitted on calibration data (s 0.52 / 0.56, with kappa tau 3.7) made 4 of 5 held-out drives
  // worse. The covariance is inflated by 3.5, which brings the online estimate's x-y-yaw NEES
  // on the calibration drives of bench/fusion_drives.sh to about 3 with the shipped tracker:
  // fixes correlated over several neighbours, counted as independent, made the window
  // overconfident.
  FixErrorModel fix_errors = [] {
    FixErrorModel m;
    m.covariance_inflation = 3.5;
    return m;
  }();
};

// The one coarse fix at the start (a GNSS fix before entering the area, or a user's pin): the
// first frame's true pose moved by a known error, with the uncertainty the user claims for it.
struct InitialFixConfig {
  double error_x_m = 1.5, error_y_m = -1.0, error_yaw_deg = 1.0;  // the error actually applied
  double sigma_xy_m = 2.0, sigma_yaw_deg = 2.0;                   // 1 sigma claimed for it
  double sigma_z_m = 0.5, sigma_roll_pitch_deg = 0.5;  // height and tilt (from an INS or level)
  // Take the start fix's velocity too (the INS's, from the first OXTS packet) to seed the
  // odometry's constant-velocity model; both the fused and the odometry-only runs use it.
  bool use_velocity = true;
};

// The initial vehicle pose from the first frame's true pose and the configured error (x, y in
// the map frame, yaw about the map's up axis), and its 6x6 covariance (lie.h tangent).
Pose3 initialFixPose(const Pose3& true_pose, const InitialFixConfig& config);
Matrix6d initialFixCovariance(const InitialFixConfig& config);

// An odometry fault injected on purpose, to show what the fusion does with one (bench/
// run_report.sh's burst): frames [first_frame, first_frame + frames) report a motion along_m
// longer along the vehicle's heading than the odometry measured, with the odometry's covariance
// unchanged, as KITTI 02's odometry over-tracked by about 0.3 m per frame at frames 929-935 while
// claiming its usual confidence. Both the fused and the odometry-only trajectories carry it.
// Off (frames 0) unless a benchmark asks for it.
struct OdometryFaultConfig {
  long first_frame = 0;
  int frames = 0;
  double along_m = 0.0;  // per faulty frame; positive: over-tracking

  bool applies(std::size_t frame) const {
    return frames > 0 && long(frame) >= first_frame && long(frame) < first_frame + frames;
  }
};

// The height factor: the vehicle a known height above a terrain model (a DEM/DTM GeoTIFF,
// io/elevation_map.h), every interval_m metres, at the smoother's predicted position.
struct ElevationConfig {
  bool enabled = true;  // when the run has a DEM (run --dem, or <root>/satellite/<drive>_dem.tif)
  double interval_m = 10.0;
  // KITTI's OXTS unit above the road: camera 0 is 1.65 m up and 0.73 m above the IMU
  // (calib_imu_to_velo.txt, calib_velo_to_cam.txt); the simulator builds its rig the same way.
  double body_height_m = 0.92;
  double sigma_m = 0.3;  // 1 sigma: the DEM's error, the road's camber, the car's lean
  // Added to DEM heights that PROJ does not convert into the drive's altitudes (a DEM whose CRS
  // names no vertical datum, or one PROJ has no grid for; io/elevation_map.h).
  double height_offset_m = 0.0;
};

// A time gap: scans further apart than max_periods median scan periods (a recording paused, a
// dropped stretch of the log). The odometry cannot say where the car went meanwhile: it restarts
// its map, and the window forgets into the frame as much as a car could have moved, so that the
// next fixes (or a relocalization search, when that is beyond the tracker's range) place it.
struct TimeGapConfig {
  double max_periods = 5.0;          // a gap is a step longer than this many median periods
  double max_speed_m_s = 40.0;       // 1 sigma of the distance moved per second of gap
  double max_yaw_rate_deg_s = 30.0;  // 1 sigma of the turn per second of gap (at most 180 deg)
};

struct FusionConfig {
  odometry::LidarOdometryConfig odometry;
  // A longer window and a looser gate than SmootherConfig's defaults: with fixes 10 m apart
  // and keyframes every metre, 20 keyframes hold only two fixes, and at 0.99 the gate rejected
  // good fixes after stretches where odometry had drifted along the track. Chosen on simulated
  // KITTI 00 / 05 / 08 runs without gravity and height: 40 and 0.999 lowered the horizontal ATE
  // of each by 9-20 % against 20 and 0.99.
  SmootherConfig smoother = [] {
    SmootherConfig c;
    c.window.window_size = 40;
    c.gate_confidence = 0.999;
    return c;
  }();
  LocalizationConfig localization;
  InitialFixConfig initial_fix;
  OdometryFaultConfig odometry_fault;
  OdometryCheckConfig odometry_check;  // each frame's odometry against the accelerometers
  GravityConfig gravity;               // roll and pitch from the accelerometers (OXTS ax, ay, az)
  ElevationConfig elevation;
  TimeGapConfig time_gap;
  RelocalizationConfig relocalization;  // when the tracker loses lock (pipeline/relocalization.h)
};

// Reads sections odometry, smoother, localization, initial_fix, odometry_fault, odometry_check,
// gravity, elevation and relocalization; the caller calls ConfigFile::finish() so that unknown
// keys are errors.
FusionConfig readFusionConfig(ConfigSection root, const FusionConfig& defaults = {});

}  // namespace pidloc
