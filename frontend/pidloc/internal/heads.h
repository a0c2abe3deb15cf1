#pragma once
// The heads on the per-point PID features: the pose regressor of each level (the paper's SPE,
// or a pooling baseline) and the covariance head of the tracker.

#include <torch/torch.h>

#include <string>

#include "pidloc/frontend/pidloc/pidloc_config.h"

namespace pidloc::net {

// The per-level pose regressor: Delta p in [-1, 1]^3 from per-point features [B, C, N].
struct PoseHeadImpl : torch::nn::Module {
  PoseHeadImpl(const PidlocNetworkConfig& config, int64_t in_channels, int64_t points);
  torch::Tensor forward(const torch::Tensor& features);  // [B, 3]

  std::string kind;
  torch::nn::Linear project{nullptr}, point_mlp_extra{nullptr};
  torch::nn::Sequential phi{nullptr}, psi{nullptr};
  torch::nn::Linear point_out{nullptr};
};
TORCH_MODULE(PoseHead);

// The covariance head (network.covariance_head: diagonal). The final estimate's error, in the
// estimate's own frame r = (longitudinal, lateral, yaw), is modelled as zero-mean Gaussian with
// independent components, sigma_d = range_d * exp(o_d), o = head(features at the final pose).
// Longitudinal and lateral are the natural axes: along a street the satellite view constrains
// the lateral offset far better than the position along the road (the paper's recalls differ
// the same way). Trained by the negative log-likelihood
//   NLL = sum_d 1/2 (r_d / sigma_d)^2 + log sigma_d,
// with r and the head's inputs detached, so the head learns the spread of the estimator without
// changing the estimate. The map-frame covariance is J diag(sigma^2) J^T, J = rotation by the
// estimate's yaw on (x, y), times `covariance_scale`, a scalar fitted afterwards on held-out
// areas (`pidloc eval --calibrate`) because errors on unseen areas are larger than on the
// training area.
struct CovarianceHeadImpl : torch::nn::Module {
  CovarianceHeadImpl(int64_t in_channels, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& features);  // [B, C, N] -> o [B, 3]

  torch::nn::Linear project{nullptr};
  torch::nn::Sequential mlp{nullptr};
};
TORCH_MODULE(CovarianceHead);

}  // namespace pidloc::net
