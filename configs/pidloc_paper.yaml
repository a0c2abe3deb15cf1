# pidloc train / eval: the PIDLoc paper's setting (Lee et al., CVPR 2025) - a GPU configuration.
# 512x512 satellite tiles at 0.2 m/px, 5000 LiDAR points in the camera's view, VGG-16 U-Net
# (ImageNet weights when `pretrained` names a file), 3 levels x 5 iterations, batch 4, 30 epochs,
# Adam 1e-4, initial noise +-20 m / +-10 deg. Keys as in configs/pidloc_cpu.yaml.

data:                             # where the samples come from and how they are perturbed
  root: data/kitti_cross_view     # cross-view KITTI (HighlyAccurate layout) or pidloc simulate output
  train_split: train              # <root>/<split>_files.txt
  ground_width: 1242              # KITTI camera 2 at full size
  ground_height: 375              # full size
  satellite_size: 512             # the tiles at full size, 0.2 m per pixel
  tile_size: 512                  # pixels of the tiles on disk
  tile_metres_per_pixel: 0.19583  # zoom 18 at latitude 49.015
  num_points: 5000                # LiDAR points in the camera's view (paper)
  min_points: 64                  # fewer is an error; fewer than num_points: resampled
  min_depth: 1.0                  # metres in front of the camera
  max_depth: 80.0                 # metres
  point_order: azimuth            # azimuth | random
  point_sampling: uniform         # uniform | range (evenly over depth bins)
  shift_x_m: 20.0                 # +-20 m
  shift_y_m: 20.0                 # +-20 m
  shift_yaw_deg: 10.0             # +-10 deg
  tiles: around-start             # around-start (cut from satellite/<drive>.tif around the perturbed start, as the run does) | ground-truth (satmap/ PNGs centred on the truth: comparison only)

network:                          # the architecture (part of the checkpoint fingerprint)
  encoder: vgg16                  # VGG-16 encoder (13 convs, 64..512 channels), random decoder
  encoder_depth: 5                # the five VGG stages
  feature_dims: [128, 128, 32]    # output channels, coarse to fine (dev code)
  pretrained: ""                  # ImageNet VGG-16 weights file, see frontend/pidloc/localizer.h
  normalize_features: true        # unit-length feature vectors
  branches: PID                   # P, I and D
  pose_head: spe                  # spatial-aware pose estimator
  positional_encoding: true       # PE of the point coordinates
  iterations: 5                   # per level
  level_scale: [1.0, 0.5, 0.25]   # largest update per iteration, x shift range
  detach_between_levels: true     # as SIBCL
  update_frame: vehicle           # vehicle | map
  head_channels: 96               # per-level Linear(C -> 96) (dev code)
  point_mlp: [256, 64, 16]        # Phi: N -> 256 -> 64 -> 16 (paper)
  pe_dims: [16, 32, 32]           # PE MLP (dev code)
  psi_dims: [128, 32]             # Psi: 96*16 -> 128 -> 32 -> 3 (dev code)
  i_radius_fraction: 0.5          # half the initial-noise radius
  i_samples_per_side: 2           # two samples per direction
  i_layout: axes                  # axes | grid
  i_yaw: true                     # candidates along yaw too
  i_scale_with_level: true        # shrink with level_scale
  d_mode: norm                    # ||de/dp||

train:                            # the optimisation
  epochs: 30                      # paper
  batch_size: 4                   # paper; per rank: a data-parallel step takes WORLD_SIZE x this
  learning_rate: 0.0001           # Adam, paper
  grad_clip: 1.0                  # max gradient norm
  yaw_loss_weight: 1.0            # per degree
  seed: 1                         # weights, data order, noise
  device: cuda                    # the paper trains on a GPU; cpu works, slowly
  threads: 8                      # CPU threads for data-side tensor work
  out: runs/pidloc_paper          # checkpoint folder
  checkpoint_every: 1000          # steps
  max_minutes: 0                  # no wall-clock budget
  log_every: 20                   # steps between loss updates
  cache_frames: false             # 19,655 full-size frames would not fit in memory
  colour_jitter: 0.0              # photometric augmentation, 0..1 (frame_loader.h); the paper names none
  init_from: ""                   # checkpoint (any configuration) whose same-named, same-shaped weights start a new run; "" = all from seed; --resume ignores it
  rank_timeout_s: 300             # data-parallel runs: seconds the ranks wait for a missing one (start, each step) before stopping
