# pidloc odometry: LiDAR odometry (KISS-ICP family). Values are the defaults of
# frontend/odometry/lidar_odometry.h: KISS-ICP's for a 64-beam scanner with 100 m range (KITTI).
# Every key is optional; an unknown key is an error. Used by `pidloc odometry --config FILE`;
# `pidloc run` reads the same `odometry:` section of its own configuration.
odometry:
  max_range: 100.0          # m; points farther are dropped (sparse, noisy)
  min_range: 5.0            # m; points nearer are dropped (the vehicle itself, blind zone)
  voxel_size: 1.0           # m; local-map voxel; keep about max_range / 100. Scans are sampled
                            # at 0.5 x voxel_size for the map and 1.5 x voxel_size for ICP
  max_points_per_voxel: 20  # map points kept per voxel
  deskew: true              # constant-velocity motion compensation (per-point time from azimuth)
  scan_period: 0.1          # s; one sweep (10 Hz); scales the deskew motion when frames drop
  initial_threshold: 4.0    # m; correspondence sigma until the vehicle has moved (KISS-ICP: 2.0)
  min_motion: 0.1           # m; prediction errors below this do not update the adaptive sigma

  registration:                   # the ICP solve
    max_iterations: 500           # ICP iterations; a frame that needs more is flagged failed
    convergence_threshold: 0.0001 # stop when the Gauss-Newton step (m, rad) is below this
    max_threads: 0                # 0: all cores (TBB), 1: serial

  health:                         # when a frame counts as failed or degenerate
    min_points: 100               # ICP source points needed, else the frame fails
    min_correspondences: 50       # correspondences needed at the last iteration, else it fails
    degenerate_ratio: 0.001       # flag degenerate when lambda_min / lambda_max of the ICP
                                  # information (rotation as arc length at the scan's RMS
                                  # range) is below this
    max_consecutive_failures: 5   # after this many failed frames in a row the map restarts

  covariance:                     # 1-sigma per axis; see LidarOdometryConfig for why the floor
    plane_sigma_scale: 2.5           # the point-to-plane covariance's sigmas (localizability.h)
                                     # times this: its residuals are not independent. Chosen on
                                     # the calibration drives c05 / c06 (README)
    prediction_sigma_translation: 0.1  # m, how far a car departs from constant velocity in one
                                       # frame: decides what no surface constrains (along a
                                       # straight road between smooth walls, say)
    prediction_sigma_rotation_deg: 1.0 # deg, likewise
    remap_information_ratio: 10.0    # a direction the scan knows less than this many times
                                     # better than the prediction takes the point-to-plane step
                                     # with the prediction; elsewhere ICP's estimate stands
    floor_sigma_translation: 0.02    # m, added to every registered frame's covariance
    floor_sigma_rotation_deg: 0.05   # deg, likewise for roll and pitch
    floor_sigma_yaw_deg: 0.01        # deg, and for the heading (about the LiDAR's up axis): with
                                     # it the per-frame heading NEES of the calibration drives
                                     # is 0.46-0.95 (1 when honest; 0.05 gives 0.04-0.10); roll
                                     # and pitch keep 0.05 (0.01 gives them a rotation NEES of
                                     # 13-20 per frame)
    failed_sigma_translation: 1.0    # m, a failed frame's constant-velocity prediction
    failed_sigma_rotation_deg: 5.0   # deg, likewise
