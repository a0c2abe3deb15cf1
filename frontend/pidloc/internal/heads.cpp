#include "pidloc/frontend/pidloc/internal/heads.h"

#include <cmath>

namespace pidloc::net {

PoseHeadImpl::PoseHeadImpl(const PidlocNetworkConfig& c, int64_t in_channels, int64_t points)
    : kind(c.pose_head) {
  const int64_t H = c.head_channels;
  project = register_module("project", torch::nn::Linear(in_channels, H));
  auto make_psi = [&](int64_t in) {
    torch::nn::Sequential s(torch::nn::Linear(in, c.psi_dims[0]), torch::nn::ReLU(),
                            torch::nn::Linear(c.psi_dims[0], c.psi_dims[1]), torch::nn::ReLU());
    torch::nn::Linear out(c.psi_dims[1], 3);
    // Start close to "no update": the first iterations then cannot throw the pose away.
    torch::NoGradGuard g;
    out->weight.mul_(0.1);
    out->bias.zero_();
    s->push_back(out);
    return s;
  };
  if (kind == "spe") {
    // Channel-shared MLP over the point dimension: the same weights for every channel.
    phi = register_module(
        "phi", torch::nn::Sequential(
                   torch::nn::Linear(points, c.point_mlp[0]), torch::nn::ReLU(),
                   torch::nn::Linear(c.point_mlp[0], c.point_mlp[1]), torch::nn::ReLU(),
                   torch::nn::Linear(c.point_mlp[1], c.point_mlp[2]), torch::nn::ReLU()));
    psi = register_module("psi", make_psi(H * c.point_mlp[2]));
  } else {
    point_mlp_extra = register_module("point_mlp", torch::nn::Linear(H, H));
    if (kind == "weighted") {
      point_out = register_module("point_out", torch::nn::Linear(H, 4));
      torch::NoGradGuard g;
      point_out->weight.mul_(0.1);
      point_out->bias.zero_();
    } else {
      psi = register_module("psi", make_psi(H));
    }
  }
}

torch::Tensor PoseHeadImpl::forward(const torch::Tensor& features) {
  // features [B, C, N] -> per point [B, N, C] -> [B, N, H]
  torch::Tensor x = torch::relu(project->forward(features.transpose(1, 2)));
  if (kind == "spe") {
    torch::Tensor w = phi->forward(x.transpose(1, 2));  // [B, H, m]
    return torch::tanh(psi->forward(w.flatten(1)));
  }
  x = torch::relu(point_mlp_extra->forward(x));
  if (kind == "avgpool") return torch::tanh(psi->forward(x.mean(1)));
  if (kind == "maxpool") return torch::tanh(psi->forward(std::get<0>(x.max(1))));
  // weighted: every point votes for an update, weighted by a softmax over points.
  const torch::Tensor o = point_out->forward(x);  // [B, N, 4]
  const torch::Tensor w = torch::softmax(o.select(2, 3), 1).unsqueeze(2);
  return (torch::tanh(o.slice(2, 0, 3)) * w).sum(1);
}

CovarianceHeadImpl::CovarianceHeadImpl(int64_t in_channels, int64_t hidden) {
  project = register_module("project", torch::nn::Linear(in_channels, hidden));
  mlp = register_module("mlp", torch::nn::Sequential(torch::nn::Linear(2 * hidden, 32),
                                                     torch::nn::ReLU(), torch::nn::Linear(32, 3)));
  // Start at sigma = range / 10: the head then only has to learn where it is better or worse.
  torch::NoGradGuard g;
  auto last = mlp->ptr<torch::nn::LinearImpl>(2);
  last->weight.mul_(0.1);
  last->bias.fill_(std::log(0.1));
}

torch::Tensor CovarianceHeadImpl::forward(const torch::Tensor& features) {
  // Mean and max over points: how well the views agree on average and at their worst.
  const torch::Tensor x = torch::relu(project->forward(features.transpose(1, 2)));  // [B, N, H]
  const torch::Tensor pooled = torch::cat({x.mean(1), std::get<0>(x.max(1))}, 1);
  return mlp->forward(pooled).clamp(-8.0, 3.0);
}

}  // namespace pidloc::net
