#include "pidloc/frontend/training/internal/losses.h"

#include <cmath>

#include "pidloc/frontend/pidloc/internal/network.h"

namespace pidloc::net {

namespace {
// Angles wrapped to (-pi, pi], elementwise.
torch::Tensor wrapAngles(const torch::Tensor& a) {
  return torch::atan2(torch::sin(a), torch::cos(a));
}

// The final estimate's error in its own frame (longitudinal, lateral, wrapped yaw), [B, 3].
torch::Tensor errorInEstimateFrame(const torch::Tensor& estimate, const torch::Tensor& gt) {
  const torch::Tensor d = estimate - gt;
  const auto [longitudinal, lateral] =
      rotateByYaw(-estimate.select(1, 2), d.select(1, 0), d.select(1, 1));
  return torch::stack({longitudinal, lateral, wrapAngles(d.select(1, 2))}, 1);
}
}  // namespace

torch::Tensor covarianceNll(const PidlocOutput& output, const torch::Tensor& gt,
                            const torch::Tensor& range) {
  const torch::Tensor z =
      errorInEstimateFrame(output.levels.back().detach(), gt) / range.view({1, 3});
  const torch::Tensor& o = output.log_sigma;
  return (0.5 * z.pow(2) * torch::exp(-2.0 * o) + o).sum(1).mean();
}

torch::Tensor pidlocLoss(const PidlocOutput& output, const torch::Tensor& gt, double yaw_weight) {
  torch::Tensor loss = torch::zeros({}, gt.options());
  for (const torch::Tensor& p : output.levels) {
    const torch::Tensor d = p - gt;
    const torch::Tensor dyaw = wrapAngles(d.select(1, 2));
    loss = loss +
           (d.select(1, 0).abs() + d.select(1, 1).abs() + yaw_weight * dyaw.abs() * (180.0 / M_PI))
               .mean();
  }
  return loss;
}

}  // namespace pidloc::net
