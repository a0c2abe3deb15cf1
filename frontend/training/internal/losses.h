#pragma once
// Training losses and the covariance of the network's estimate.

#include <torch/torch.h>

namespace pidloc::net {

struct PidlocOutput;  // network.h

// Sum over levels of the batch-mean L1 pose error: |dx| + |dy| in metres plus
// yaw_weight * |dyaw| in degrees (wrapped).
torch::Tensor pidlocLoss(const PidlocOutput& output, const torch::Tensor& ground_truth,
                         double yaw_weight);

// The covariance head's Gaussian NLL for the final level (see CovarianceHead), batch mean.
torch::Tensor covarianceNll(const PidlocOutput& output, const torch::Tensor& ground_truth,
                            const torch::Tensor& range);

}  // namespace pidloc::net
