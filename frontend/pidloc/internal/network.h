#pragma once
// The PIDLoc network in LibTorch. Internal: only frontend/pidloc and frontend/training sources,
// their tests and the benchmark include this header (it pulls in torch/torch.h); everything else
// uses localizer.h.
//
// Pose p = (x, y, yaw): vehicle (IMU) pose in the tile frame, East / North metres from the tile
// centre, yaw in radians counter-clockwise from East (see frame.h).
//
// One file per concern: frame_batch (frames as tensors), projection (points into the tile and
// the image, bilinear sampling, the pose update), unet (the shared feature encoder), heads (SPE
// pose regressor, covariance head); the training losses are frontend/training's. This file wires
// them into the P, I and D branches and the coarse-to-fine iterations.

#include <torch/torch.h>

#include <vector>

#include "pidloc/frontend/pidloc/internal/frame_batch.h"
#include "pidloc/frontend/pidloc/internal/heads.h"
#include "pidloc/frontend/pidloc/internal/projection.h"
#include "pidloc/frontend/pidloc/internal/unet.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"

namespace pidloc::net {

struct PidlocOutput {
  std::vector<torch::Tensor> levels;      // pose after each level [B, 3]
  std::vector<torch::Tensor> iterations;  // pose after every iteration [B, 3]
  torch::Tensor log_sigma;                // o [B, 3] (see CovarianceHead); undefined without one
};

struct PidlocNetImpl : torch::nn::Module {
  explicit PidlocNetImpl(const PidlocConfig& config);
  PidlocOutput forward(const FrameBatch& batch);

  // The per-point PID(+PE) features of one iteration at `level` for poses p [B, 3], exposed
  // for tests: [B, C_in, N]. `e_out` and `de_dp_out` (optional) receive e(P) [B, C, N] and
  // de/dp [B, C, N, 3] in physical units (metres, metres, radians).
  torch::Tensor pointFeatures(int level, const torch::Tensor& pose, const torch::Tensor& fg,
                              const torch::Tensor& fs, const FrameBatch& batch,
                              torch::Tensor* e_out = nullptr, torch::Tensor* de_dp_out = nullptr);
  // Candidate offsets of the I branch at `level` in the update frame, [K, 3] physical units.
  torch::Tensor candidateOffsets(int level) const;
  int64_t inputChannels(int level) const;

  PidlocConfig config;
  bool use_i = false, use_d = false;
  UNet unet{nullptr};
  torch::nn::Sequential pe{nullptr};
  std::vector<PoseHead> heads;
  CovarianceHead covariance_head{nullptr};
  torch::Tensor covariance_scale;  // [1] buffer, 1 until calibrated
  torch::Tensor k_p, k_i, k_d;     // [3] learnable gains, one per level, initialised to 1
  torch::Tensor range;             // [3] shift range (m, m, rad), a buffer
};
TORCH_MODULE(PidlocNet);

// Map-frame covariances [B, 3, 3] (x, y, yaw) of the final estimates, scaled by
// covariance_scale.
torch::Tensor mapCovariance(const PidlocOutput& output, const torch::Tensor& range,
                            const torch::Tensor& covariance_scale);

}  // namespace pidloc::net
