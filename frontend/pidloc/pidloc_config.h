#pragma once
// The PIDLoc configuration (configs/pidloc_cpu.yaml, configs/pidloc_paper.yaml): plain structs
// with defaults, filled from YAML through the validating ConfigFile reader. No LibTorch here, so
// every user of the configuration compiles without it.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pidloc {

struct PidlocDataConfig {
  std::string root;  // cross-view layout folder (train); eval takes --data
  std::string train_split = "train";
  int ground_width = 320, ground_height = 96;  // network input; images are resized to this
  int satellite_size = 192;                    // network input; tiles are resized to this
  int tile_size = 512;                         // pixels of the tiles on disk
  double tile_metres_per_pixel = 0.19583;      // of the tiles on disk
  int num_points = 512;                        // LiDAR points kept in the camera's view
  int min_points = 16;                         // fewer in view is an error (see frame.h)
  double min_depth = 1.0, max_depth = 80.0;    // metres along the camera axis
  std::string point_order = "azimuth";         // azimuth | random
  // How the num_points are drawn from those in view (frame.h); it changes no tensor's
  // shape, so it is outside the fingerprint and a model may be evaluated with the other one:
  //   uniform  every point in view equally likely (most then lie within 10 m);
  //   range    evenly over range bins, so far points, which pin yaw, are as many as near ones.
  std::string point_sampling = "uniform";
  double shift_x_m = 20.0, shift_y_m = 20.0, shift_yaw_deg = 10.0;  // initial-pose noise
  // Where a frame's satellite tile is centred (frontend/training/frame_loader.h); a protocol,
  // not part of the network, so outside the fingerprint:
  //   around-start  cut from the drive's GeoTIFF around the perturbed starting pose, as
  //                 `pidloc run` cuts around its prediction (the default: no truth in the input);
  //   ground-truth  the layout's satmap/ PNGs, centred on the true pose (the cross-view KITTI
  //                 layout's tiles; for comparison with published numbers only).
  std::string tiles = "around-start";
};

struct PidlocNetworkConfig {
  std::string encoder = "custom";               // custom | vgg16
  std::vector<int> encoder_widths{16, 32, 64};  // one per encoder stage (vgg16: fixed)
  std::vector<int> encoder_convs{1, 2, 2};      // 3x3 convolutions per stage
  std::vector<int> feature_dims{32, 16, 16};    // output channels, coarse to fine (3 levels)
  std::string pretrained;                       // vgg16 weights file (see network.h), optional
  bool normalize_features = true;
  std::string branches = "PID";   // P | PI | PD | PID
  std::string pose_head = "spe";  // spe | avgpool | maxpool | weighted
  bool positional_encoding = true;
  int iterations = 5;                               // per level
  std::vector<double> level_scale{1.0, 0.5, 0.25};  // update range per level (x shift range)
  bool detach_between_levels = true;
  std::string update_frame = "vehicle";    // vehicle | map
  int head_channels = 32;                  // per-point channel projection before Phi
  std::vector<int> point_mlp{128, 32, 8};  // Phi over the point dimension N -> ...
  std::vector<int> pe_dims{16, 32, 32};    // PE MLP 3 -> ...
  std::vector<int> psi_dims{128, 32};      // Psi hidden layers, then 3
  double i_radius_fraction = 0.5;          // candidate radius / shift range
  int i_samples_per_side = 2;
  std::string i_layout = "axes";  // axes | grid
  bool i_yaw = true;              // candidates along yaw as well
  bool i_scale_with_level = true;
  std::string d_mode = "norm";  // norm | signed
  // none | diagonal: a head that predicts the standard deviations of the final estimate
  // (longitudinal, lateral, yaw in the estimate's frame), trained by a Gaussian NLL (network.h).
  std::string covariance_head = "none";
};

struct PidlocTrainConfig {
  int epochs = 10;
  int batch_size = 2;
  double learning_rate = 1e-4;
  double grad_clip = 1.0;        // max gradient norm over all parameters
  double yaw_loss_weight = 1.0;  // per degree, against metres for x and y
  double nll_weight = 1.0;       // weight of the covariance head's NLL (covariance_head only)
  std::uint64_t seed = 1;
  std::string device = "cpu";
  int threads = 1;
  std::string out = "runs/pidloc";  // checkpoint folder
  int checkpoint_every = 200;       // steps
  double max_minutes = 0.0;         // wall-clock budget, 0 = none
  int log_every = 10;               // steps between progress-bar loss updates
  bool cache_frames = true;         // keep decoded, resized frames in memory after epoch 1
  double colour_jitter = 0.0;       // photometric augmentation strength (training/frame_loader.h)
  // A checkpoint of any configuration whose parameters of equal name and shape start a new run
  // (the rest from `seed`); empty: all from `seed`. Ignored by --resume, which has its own.
  std::string init_from;
  // Data-parallel runs (launch_environment.h): how long the ranks wait for each other, to
  // assemble at the start and in every step's all-reduce, before a missing rank ends the run.
  double rank_timeout_s = 300.0;
};

struct PidlocConfig {
  PidlocDataConfig data;
  PidlocNetworkConfig network;
  PidlocTrainConfig train;
  std::string source_text;  // the YAML it was read from, stored in checkpoints

  // A hash of everything that shapes the network's parameters or inputs (not training
  // settings): checkpoints carry it, and loading one into another configuration fails.
  std::string fingerprint() const;
  std::string describeArchitecture() const;
};

// Reads and validates a configuration; unknown keys and out-of-range values are DataErrors.
PidlocConfig loadPidlocConfig(const std::filesystem::path& path);
PidlocConfig parsePidlocConfig(const std::string& text, const std::string& source);

}  // namespace pidloc
