# The fourteenth session's tracker run (2026-12-18): configs/pidloc_track.yaml started from the shipped
# tracker (init_from) at learning rate 1e-4 with yaw weighed twice (yaw_loss_weight 2), seed 14;
# stopped at step 3,800 (36 min) in resume/pidloc_cpu_track_yaw_last.pt. To continue:
#   mkdir -p R && cp models/resume/pidloc_cpu_track_yaw_last.pt R/last.pt
#   build/bin/pidloc train --config models/resume/pidloc_cpu_track_yaw_run.yaml --data D --out R --resume
# pidloc run: the PIDLoc network as a tracker inside the sliding window. configs/pidloc_cpu.yaml
# with the initial-pose noise of tracking (the smoother's prediction is within a few metres; the
# paper's +-20 m / +-10 deg is the single-frame protocol) and a covariance head for the factor.
# Every key is optional; the value shown is the one this configuration uses. Keys under `data`
# and `network` shape the network: a checkpoint only loads into the configuration it was trained
# with (its fingerprint). `train` keys and data.root may change between runs (--resume works).

data:                             # where the samples come from and how they are perturbed
  root: /tmp/pidloc-net/sim       # cross-view layout to train on (pidloc simulate --out); --data overrides
  train_split: train              # <root>/<split>_files.txt
  ground_width: 256               # network input width; camera images are resized to it (K follows)
  ground_height: 80               # network input height
  satellite_size: 160             # network input; 512 px tiles resized -> 0.63 m per input pixel
  tile_size: 512                  # pixels of the tiles on disk (others are a DataError)
  tile_metres_per_pixel: 0.19583  # metres per pixel of the tiles on disk (zoom 18 at lat 49.015)
  num_points: 256                 # LiDAR points sampled in the camera's view (paper: 5000)
  min_points: 16                  # fewer points in view is an error; fewer than num_points: resampled
  min_depth: 1.0                  # metres in front of the camera
  max_depth: 60.0                 # metres; farther points are dropped
  point_order: azimuth            # azimuth (left to right, gives Phi's point index a meaning) | random
  point_sampling: range           # uniform (most points then within 10 m) | range (evenly over depth bins: far points pin yaw)
  shift_x_m: 5.0                  # initial-pose noise range, east (uniform +-), and test-line scale
  shift_y_m: 5.0                  # north
  shift_yaw_deg: 5.0              # yaw, degrees
  tiles: around-start             # around-start (cut from satellite/<drive>.tif around the perturbed start, as the run does) | ground-truth (satmap/ PNGs centred on the truth: comparison only)

network:                          # the architecture (part of the checkpoint fingerprint)
  encoder: custom                 # custom (widths below, from scratch) | vgg16 (paper; 64..512, 13 convs)
  encoder_depth: 3                # encoder stages (custom only); outputs at strides 4, 2, 1
  encoder_widths: [8, 16, 32]     # channels per stage (the decoder mirrors them)
  encoder_convs: [1, 1, 1]        # 3x3 convolutions per stage
  feature_dims: [16, 16, 8]       # output feature channels, coarse to fine
  pretrained: ""                  # VGG-16 weight archive (encoder: vgg16 only); empty = from scratch
  normalize_features: true        # unit-length feature vectors before comparison
  branches: PID                   # P | PI | PD | PID (the paper's ablation)
  pose_head: spe                  # spe | avgpool | maxpool | weighted (pose head ablation)
  positional_encoding: true       # PE of point coordinates into the SPE
  iterations: 5                   # pose updates per level (paper: 5)
  level_scale: [1.0, 0.5, 0.25]   # largest update per iteration, x shift range, coarse to fine
  detach_between_levels: true     # stop gradients between levels (as SIBCL)
  update_frame: vehicle           # vehicle (update in the current estimate's frame) | map
  head_channels: 32               # per-point channel projection before Phi (dev code: 96)
  point_mlp: [64, 16, 8]          # Phi over the point dimension: N -> 64 -> 16 -> 8 (paper: 256, 64, 16)
  pe_dims: [16, 32, 32]           # PE MLP 3 -> 16 -> 32 -> 32 (dev code)
  psi_dims: [128, 32]             # Psi: flattened -> 128 -> 32 -> 3, tanh
  i_radius_fraction: 0.5          # I-branch candidate radius, fraction of the shift range (paper: half)
  i_samples_per_side: 2           # candidates per direction per axis (paper: two)
  i_layout: axes                  # axes (along x, y) | grid (full x-y grid)
  i_yaw: true                     # candidates along yaw as well
  i_scale_with_level: true        # shrink the candidate radius with level_scale (coarse to fine)
  d_mode: norm                    # norm (||de/dp|| over directions) | signed (the three derivatives)
  covariance_head: diagonal       # none | diagonal: sigmas (longitudinal, lateral, yaw) of the estimate

train:                            # the optimisation
  epochs: 40                      # passes over the training split (max_minutes may stop it first)
  batch_size: 4                   # frames per step and rank (paper: 4); a data-parallel step takes WORLD_SIZE x this
  learning_rate: 0.0001           # Adam (paper: 1e-4; higher here for the short CPU budget)
  grad_clip: 5.0                  # max gradient norm over all parameters (0 = off)
  yaw_loss_weight: 2.0            # L1 loss weight per degree of yaw against metres of x and y
  nll_weight: 1.0                 # weight of the covariance head's Gaussian NLL
  seed: 14                        # weights, data order and training noise
  device: cpu                     # cpu | cuda | cuda:N
  threads: 1                      # LibTorch intra-op threads
  out: runs/pidloc_trk_yaw     # checkpoint folder: last.pt (resumable), model.pt (final)
  checkpoint_every: 100           # steps between checkpoints (also at every epoch end)
  max_minutes: 60                 # wall-clock budget; stops cleanly with a checkpoint (0 = none)
  log_every: 5                    # steps between loss updates on the progress bar
  cache_frames: true              # keep decoded frames in memory, with the map piece that tiles around any start are cut from (1-2 MB each)
  colour_jitter: 0.6              # photometric augmentation, 0..1 (frame_loader.h): unseen areas have other palettes
  init_from: models/pidloc_cpu_track.pt                   # checkpoint (any configuration) whose same-named, same-shaped weights start a new run; "" = all from seed; --resume ignores it
  rank_timeout_s: 300             # data-parallel runs: seconds the ranks wait for a missing one (start, each step) before stopping
