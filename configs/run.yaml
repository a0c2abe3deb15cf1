# pidloc run: LiDAR odometry fused with PIDLoc satellite fixes (pipeline/cross_view_fusion.h).
# Every key is optional; the value shown is the default. Unknown keys are errors.
# `pidloc run --config configs/run.yaml` reads this file; --model overrides localization.model.

localization:                   # PIDLoc as an absolute pose factor
  model: ""                     # checkpoint with a covariance head; "" = models/pidloc_cpu_track_yaw.pt
  interval_m: 10.0              # metres travelled between PIDLoc fixes (each becomes a keyframe)
  threads: 1                    # LibTorch threads for inference
  max_nodata_fraction: 0.05     # tiles with more black (no-data) pixels give no fix
  floor_sigma_xy_m: 0.1         # m, added to every fix's sigma in x and y (map registration error)
  floor_sigma_yaw_deg: 0.1      # deg, likewise for yaw
                                # A fix echoes the pose it starts from: its error is about
                                # s x the prediction's (pipeline/fix_error_model.h). The factor
                                # scales the fix's innovation by 1 / (1 - s) and its covariance
                                # by covariance_inflation / (1 - s)^2. tools/fix_error_model.py
                                # fits them on calibration data; for the shipped tracker the
                                # fitted slopes made 4 of 5 held-out drives worse than leaving
                                # the echo in (README), so they are 0.
  echo_slope_xy: 0.0            # s for x and y, in [0, 0.95]; 0 = the fix is independent
  echo_slope_yaw: 0.0           # s for yaw
  covariance_inflation: 3.5     # kappa tau >= 1: the residuals' scale times their correlation
                                # time in fixes (1 = independent fixes with honest sigmas).
                                # 3.5 puts the online x-y-yaw NEES of the calibration drives
                                # (bench/fusion_drives.sh) at 3.04 with the shipped tracker

initial_fix:                    # the one coarse fix at the start (no GNSS after it)
  error_x_m: 1.5                # m, error applied to the first true pose, east
  error_y_m: -1.0               # m, north
  error_yaw_deg: 1.0            # deg, heading
  sigma_xy_m: 2.0               # m, 1 sigma the run assumes for it, east and north
  sigma_yaw_deg: 2.0            # deg, heading
  sigma_z_m: 0.5                # m, height
  sigma_roll_pitch_deg: 0.5     # deg, tilt (from an INS or the car being level)
  use_velocity: true            # also take the start's velocity (first OXTS packet) to seed odometry

odometry_check:                 # each frame's odometry against the accelerometers (pipeline/odometry_check.h)
  enabled: true                 # a frame whose velocity the accelerometers contradict takes theirs
  acceleration_sigma: 0.5       # m/s^2, 1 sigma of the accelerometers' acceleration per axis
  gate_confidence: 0.9999       # chi-square(3) probability that a consistent frame passes
  initial_velocity_sigma: 0.1   # m/s, of the start fix's velocity (initial_fix.use_velocity)
  max_rejections_in_row: 10     # then the filter, not the odometry, is taken to be wrong: it restarts

odometry_fault:                 # a fault injected on purpose (bench/run_report.sh's burst); off by default
  first_frame: 0                # first frame whose odometry motion is made too long
  frames: 0                     # how many frames in a row (0 = no fault)
  along_m: 0.0                  # m added forward to each of their motions, covariance unchanged
                                # (KITTI 02's odometry over-tracked ~0.3 m per frame at 929-935)

gravity:                        # roll and pitch from the accelerometers (pipeline/gravity_estimator.h)
  enabled: true                 # a GravityFactor every window_s; needs the drive's OXTS packets
  window_s: 4.0                 # s of accelerometer readings per measurement; the vehicle's own
                                # acceleration comes from a fit to the odometry's positions
  sigma_deg: 0.5                # deg, 1 sigma claimed for each measurement's tilt
  max_magnitude_error: 0.3      # m/s^2; a measurement whose |g| is further from 9.80665 is dropped

elevation:                      # z from a terrain model: run --dem, or <root>/satellite/<drive>_dem.tif
  enabled: true                 # used when the run has a DEM; without one, height is odometry's
  interval_m: 10.0              # metres travelled between height measurements
  body_height_m: 0.92           # m, the vehicle (IMU) above the road: KITTI's OXTS unit
  sigma_m: 0.3                  # m, 1 sigma: the DEM's error, road camber, the car's lean
  height_offset_m: 0.0          # m added to DEM heights that PROJ does not convert to the drive's
                                # (WGS84 ellipsoidal) altitudes: no vertical datum, or no geoid grid

time_gap:                       # scans far apart in time (pipeline/fusion_config.h's TimeGapConfig)
  max_periods: 5.0              # a step longer than this many median scan periods is a gap: the
                                # odometry restarts its map and the window forgets
  max_speed_m_s: 40.0           # 1 sigma of the distance moved per second of gap
  max_yaw_rate_deg_s: 30.0      # 1 sigma of the turn per second of gap (at most 180 deg)
relocalization:                 # when the tracker loses lock (pipeline/relocalization.h)
  enabled: true                 # search with the wide model while lost; false: the tracker alone
  model: ""                     # the +-20 m single-frame model; "" = models/pidloc_cpu_wide.pt
  capture_sigma_xy_m: 2.5       # m; lost when the prediction's horizontal 1 sigma exceeds this
                                # (the tracker is trained on starts within +-5 m, i.e. 2 sigma)
  capture_sigma_yaw_deg: 2.5    # deg; ... or its yaw 1 sigma exceeds this (trained on +-5 deg)
  lost_after_rejections: 3      # ... or this many fixes in a row failed the gate
  reanchor: true                # ... unless those fixes agree with each other (chi-square(3) at the
                                # smoother's gate_confidence): then the window, not they, is wrong,
                                # and the last re-anchors it (relocalization.h); false: lock is lost
  search_interval_m: 10.0       # metres travelled between searches while lost (the tracker's
                                # fixes keep localization.interval_m)
  probes: 1                     # wide-model starts per search, spread along the predicted heading;
                                # 1: the search says nothing along the road (with the shipped
                                # wide model 3 probes agree along it only by chance:
                                # relocalization.h)
  probe_spacing_m: 10.0         # m between them; the middle one is the window's prediction
  passes: 2                     # wide-model refinements per probe, each from the last's output
  agree_probes: 2               # the search places the car along the road only when this many
  agree_along_m: 4.0            # probes end within this many metres of each other along it
                                # (else the wide model only echoes, or the road is featureless)
  search_sigma_cross_m: 2.0     # m; 1 sigma of a search as a fix in the window: across the
                                # predicted heading (the wide model is good across the road) ...
  search_sigma_along_m: 4.0     # m; ... along it, where the probes agreed ...
  search_sigma_along_unobserved_m: 1000.0  # m; ... where they did not (the fix then keeps the
                                # prediction's along-road position: it says nothing along it)
  search_sigma_yaw_deg: 4.0     # deg; ... and heading
  lookalike_core_sigma_m: 0.96  # m; a search's error across the road is N(0, this^2) ...
  lookalike_sigma_m: 9.85       # m; ... or, on a look-alike place, N(0, this^2) ...
  lookalike_weight: 0.17        # ... with this probability (0: no test). A search that the
                                # look-alike explains better, given the window's own doubt, is
                                # not fed (relocalization.h); tools/search_error_model.py fits
                                # the three on calibration runs' searches.csv
  agree_searches: 3             # searches in a row that must pass the window's gate (agree through
                                # the odometry with those before) and land within the tracker's
                                # range (2 capture sigmas) of the prediction, with the window back
                                # in the capture range, before the tracker's fixes take over again
  grid:                         # every search since the loss against every place the vehicle may
                                # be: rigid corrections (x, y, yaw) of the odometry's chain since
                                # the first search (pipeline/hypothesis_grid.h)
    enabled: true               # false: the window alone judges the searches
    cell_m: 1.0                 # m between hypotheses in x and y (a search's core error is 0.96 m)
    cell_yaw_deg: 0.5           # deg between them in yaw
    extent_sigmas: 3.0          # the grid spans this many of the window's sigmas at the loss ...
    min_extent_m: 20.0          # ... at least this far either way in x and y (a look-alike's
                                # sigma is 9.85 m; a window the gate disproved is floored at 5 m)
    max_extent_m: 45.0          # ... at most this far (a kidnapped start's 20 m sigma: 3 sigmas)
    min_extent_yaw_deg: 5.0     # ... and in yaw, at least ...
    max_extent_yaw_deg: 15.0    # ... at most
    odometry_drift: 0.01        # the odometry's 1-sigma drift per metre since the first search
                                # (measured t_err 0.5-0.7 %, rounded up)
    confidence: 0.9             # the mode's component must hold this much of the posterior ...
    min_searches: 3             # ... after at least this many searches ...
    component_m: 4.0            # m; (the component: within this across the mode's heading ...
    component_yaw_deg: 2.5      # deg; ... and this in yaw; all along the road)
    overrule_gate_confidence: 0.99  # ... and the window's prediction must fail this chi-square(3)
                                # gate against the grid's estimate for the grid to overrule it:
                                # the window then forgets its past at that frame (its odometry
                                # as unsure as the window was at the loss) and takes the estimate.
                                # 0.99 rather than the window's 0.999, which let a window 10 m
                                # off stand against a grid 0.8 m off (Mahalanobis squared 13.2)

smoother:                       # the sliding window (backend/sliding_window_smoother.h)
  window_size: 40               # keyframes optimized together; older ones are marginalized
  keyframe_distance_m: 1.0      # new keyframe after this much translation ...
  keyframe_angle_deg: 10.0      # ... or this much rotation
  absolute_loss: huber          # robust loss of the fixes: none | huber | cauchy | tukey
  absolute_loss_threshold: 1.345  # its threshold in whitened units (GTSAM's defaults: 1.345 huber)
  gate_confidence: 0.999        # chi-square(3) gate on fixes against the prediction; 0 disables it
  max_consecutive_rejections: 5 # after this many rejected fixes in a row the next is let through
  max_consecutive_gravity_rejections: 1  # likewise for gravity readings (one every window_s);
                                # gravity is the same chi-square gate, 2 degrees of freedom
  max_consecutive_height_rejections: 1   # likewise for DEM heights (1 degree of freedom)
  max_iterations: 10            # Ceres iterations per window update

# LiDAR odometry, as configs/odometry.yaml:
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
