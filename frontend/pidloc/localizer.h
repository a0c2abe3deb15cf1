#pragma once
// The PIDLoc localizer: ground image + LiDAR + satellite tile + initial pose -> (x, y, yaw).
// LibTorch stays behind the pimpl; this header compiles without it.
//
// Checkpoints (one file, written atomically): the configuration's YAML text and fingerprint,
// the network's parameters and, for training checkpoints, the optimizer state and the position
// in the data (epoch, step), so `pidloc train --resume` continues exactly where it stopped.
//
// VGG-16 weights (network.encoder: vgg16, network.pretrained: FILE): a torch::serialize archive
// or TorchScript module whose tensors are named like torchvision's vgg16().features with dots
// replaced by underscores (features_0_weight, features_0_bias, ..., features_28_bias). From
// Python: register those tensors as buffers of an nn.Module, torch.jit.script(m).save(FILE).

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "pidloc/frontend/pidloc/frame.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

struct PidlocResult {
  Pose2 pose;
  std::vector<Pose2> levels;  // after each level, coarse to fine
  // Map-frame covariance of `pose` (x, y, yaw order), from network.covariance_head; none
  // without one.
  std::optional<Eigen::Matrix3d> covariance;
};

class PidlocLocalizer {
 public:
  // Fresh weights, seeded by config.train.seed; VGG-16 weights loaded when configured.
  explicit PidlocLocalizer(const PidlocConfig& config);
  // The configuration comes from the checkpoint.
  static PidlocLocalizer load(const std::filesystem::path& checkpoint);
  // Fails with a DataError when the checkpoint was made with another configuration.
  static PidlocLocalizer load(const std::filesystem::path& checkpoint,
                              const PidlocConfig& expected);
  PidlocLocalizer(PidlocLocalizer&&) noexcept;
  PidlocLocalizer& operator=(PidlocLocalizer&&) noexcept;
  ~PidlocLocalizer();

  std::vector<PidlocResult> localize(const std::vector<PidlocFrame>& frames) const;
  PidlocResult localize(const PidlocFrame& frame) const;
  void save(const std::filesystem::path& checkpoint) const;  // weights + configuration
  const PidlocConfig& config() const;
  std::size_t parameterCount() const;
  // The covariance head's calibration: every covariance is multiplied by this scalar (stored
  // in checkpoints; 1 after training). `pidloc eval --calibrate` fits it
  // (meanMatchingCovarianceScale in localization_metrics.h).
  bool hasCovariance() const;
  double covarianceScale() const;
  void setCovarianceScale(double scale);

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  explicit PidlocLocalizer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// What a checkpoint file says about itself, without building a network.
// How far a training run got. A data-parallel step consumes WORLD_SIZE x train.batch_size
// samples, so a run resumed at another world size continues from `samples`.
struct TrainingProgress {
  long long epoch = 0, step = 0;
  long long samples = 0;  // 0 in checkpoints from before data-parallel training
  int world_size = 1;
};

struct CheckpointInfo : TrainingProgress {
  std::string fingerprint, config_text;
  bool has_optimizer = false;
};
CheckpointInfo readCheckpointInfo(const std::filesystem::path& checkpoint);
// The configuration a checkpoint was trained with (its stored YAML, parsed and validated).
PidlocConfig storedPidlocConfig(const std::filesystem::path& checkpoint);

// LibTorch's intra-op threads (torch::set_num_threads); 1 by default in Debian's build.
void setPidlocThreads(int threads);

}  // namespace pidloc
