#include "pidloc/frontend/pidloc/internal/network.h"

#include <fmt/format.h>

#include <cmath>

namespace pidloc::net {

PidlocNetImpl::PidlocNetImpl(const PidlocConfig& c) : config(c) {
  const PidlocNetworkConfig& n = c.network;
  use_i = n.branches.find('I') != std::string::npos;
  use_d = n.branches.find('D') != std::string::npos;
  unet = register_module("unet", UNet(n));
  if (n.positional_encoding) {
    pe = register_module("pe", torch::nn::Sequential(
                                   torch::nn::Linear(3, n.pe_dims[0]), torch::nn::ReLU(),
                                   torch::nn::Linear(n.pe_dims[0], n.pe_dims[1]), torch::nn::ReLU(),
                                   torch::nn::Linear(n.pe_dims[1], n.pe_dims[2])));
  }
  for (int l = 0; l < 3; ++l) {
    heads.push_back(register_module(fmt::format("pose_head{}", l),
                                    PoseHead(n, inputChannels(l), c.data.num_points)));
  }
  if (n.covariance_head != "none") {
    covariance_head =
        register_module("covariance_head", CovarianceHead(inputChannels(2), n.head_channels));
  }
  covariance_scale = register_buffer("covariance_scale", torch::ones({1}));
  k_p = register_parameter("k_p", torch::ones({3}));
  k_i = register_parameter("k_i", torch::ones({3}));
  k_d = register_parameter("k_d", torch::ones({3}));
  range = register_buffer("range", torch::tensor({c.data.shift_x_m, c.data.shift_y_m,
                                                  c.data.shift_yaw_deg * M_PI / 180.0},
                                                 torch::kFloat32));
}

torch::Tensor PidlocNetImpl::candidateOffsets(int level) const {
  const PidlocNetworkConfig& n = config.network;
  const double scale =
      n.i_radius_fraction * (n.i_scale_with_level ? n.level_scale[std::size_t(level)] : 1.0);
  const int S = n.i_samples_per_side;
  const double rx = config.data.shift_x_m * scale, ry = config.data.shift_y_m * scale;
  const double ryaw = config.data.shift_yaw_deg * M_PI / 180.0 * scale;
  // Radius `scale * range`, step radius / S: "two samples per direction" for S = 2.
  std::vector<float> v;
  auto add = [&](double x, double y, double yaw) {
    v.push_back(float(x));
    v.push_back(float(y));
    v.push_back(float(yaw));
  };
  if (n.i_layout == "grid") {
    for (int i = -S; i <= S; ++i)
      for (int j = -S; j <= S; ++j)
        if (i != 0 || j != 0) add(rx * i / S, ry * j / S, 0.0);
  } else {
    for (int s = 1; s <= S; ++s)
      for (int sign : {-1, 1}) {
        add(sign * rx * s / S, 0.0, 0.0);
        add(0.0, sign * ry * s / S, 0.0);
      }
  }
  if (n.i_yaw)
    for (int s = 1; s <= S; ++s)
      for (int sign : {-1, 1}) add(0.0, 0.0, sign * ryaw * s / S);
  return torch::from_blob(v.data(), {int64_t(v.size() / 3), 3}, torch::kFloat32).clone();
}

int64_t PidlocNetImpl::inputChannels(int level) const {
  const PidlocNetworkConfig& n = config.network;
  const int64_t C = n.feature_dims[std::size_t(level)];
  int64_t in = C;
  if (use_i) in += C * candidateOffsets(level).size(0);
  if (use_d) in += n.d_mode == "signed" ? 3 * C : C;
  if (n.positional_encoding) in += n.pe_dims[2];
  return in;
}

// The D branch, derived. For a LiDAR point with vehicle-frame coordinates (a, b) and pose
// p = (x, y, yaw), its satellite position (east E, north N) and original-tile pixel (u, v) are
//   E = x + cos(yaw) a - sin(yaw) b,        N = y + sin(yaw) a + cos(yaw) b,
//   u = T/2 + E / mpp,                      v = T/2 - N / mpp,
// and in the pixels of a level map S_l pixels wide u_l = (u + 1/2) S_l / T - 1/2 (same for v),
// so du_l/dp = (S_l / T) du/dp with
//   du/dx = 1/mpp,  du/dy = 0,       du/dyaw = -(N - y) / mpp,
//   dv/dx = 0,      dv/dy = -1/mpp,  dv/dyaw = -(E - x) / mpp.
// F_g[I_g] does not depend on p, hence for each channel and point
//   de/dp = dF_s/du_l * du_l/dp + dF_s/dv_l * dv_l/dp,
// with dF_s/du_l, dF_s/dv_l the derivatives of the bilinear interpolant (bilinearSample):
//   dF/du = (1 - fy)(F01 - F00) + fy (F11 - F10),   dF/dv = (1 - fx)(F10 - F00) + fx (F11 - F01).
// Each direction is scaled by its shift range (20 m, 20 m, 10 deg) so that the three are in the
// units of the pose update; d_mode "norm" feeds k_d * sqrt(sum_d (range_d de/dp_d)^2) per
// channel and point, "signed" the three scaled derivatives themselves.
torch::Tensor PidlocNetImpl::pointFeatures(int level, const torch::Tensor& pose,
                                           const torch::Tensor& fg, const torch::Tensor& fs,
                                           const FrameBatch& batch, torch::Tensor* e_out,
                                           torch::Tensor* de_dp_out) {
  const PidlocNetworkConfig& n = config.network;
  const bool vehicle = n.update_frame == "vehicle";
  const int64_t B = pose.size(0), N = batch.points_vehicle.size(1), C = fg.size(1);
  const torch::Tensor scale = (fs.size(3) / batch.tile.select(1, 0)).view({B, 1, 1});
  auto to_level = [&](const torch::Tensor& u) { return (u + 0.5) * scale - 0.5; };

  const bool want_d = use_d || de_dp_out;
  const SatelliteProjection base =
      projectToSatellite(batch.points_vehicle, pose.unsqueeze(1), batch.tile, want_d);
  const BilinearSample s =
      bilinearSample(fs, to_level(base.u).squeeze(1), to_level(base.v).squeeze(1), want_d);
  const torch::Tensor e = s.value - fg;
  if (e_out) *e_out = e;
  std::vector<torch::Tensor> parts{k_p[level] * e};

  if (use_i) {
    const torch::Tensor offsets = candidateOffsets(level).to(pose.options());
    const int64_t K = offsets.size(0);
    const torch::Tensor poses = applyDelta(pose, offsets.unsqueeze(0).expand({B, K, 3}), vehicle);
    const SatelliteProjection cand =
        projectToSatellite(batch.points_vehicle, poses, batch.tile, false);
    const BilinearSample sc = bilinearSample(fs, to_level(cand.u).reshape({B, K * N}),
                                             to_level(cand.v).reshape({B, K * N}), false);
    const torch::Tensor ek = sc.value.view({B, C, K, N}) - fg.unsqueeze(2);
    parts.push_back(k_i[level] * ek.reshape({B, C * K, N}));
  }
  if (want_d) {
    const torch::Tensor du = base.du_dp.squeeze(1) * scale;  // [B, N, 3]
    const torch::Tensor dv = base.dv_dp.squeeze(1) * scale;
    const torch::Tensor de =
        s.du.unsqueeze(-1) * du.unsqueeze(1) + s.dv.unsqueeze(-1) * dv.unsqueeze(1);
    if (de_dp_out) *de_dp_out = de;
    if (use_d) {
      const torch::Tensor scaled = de * range.to(de.options()).view({1, 1, 1, 3});
      if (n.d_mode == "signed") {
        parts.push_back(k_d[level] * scaled.permute({0, 1, 3, 2}).reshape({B, 3 * C, N}));
      } else {
        parts.push_back(k_d[level] * torch::sqrt(scaled.pow(2).sum(-1) + 1e-12));
      }
    }
  }
  if (n.positional_encoding) {
    // Coordinates relative to the current estimate (vehicle frame, or map-aligned for map-frame
    // updates), never the absolute tile position: that would let the head learn where the tile
    // centre is (the start under around-start tiles, the truth under ground-truth ones).
    torch::Tensor xyz = batch.points_vehicle;
    if (!vehicle) {
      const auto [a, b] =
          rotateByYaw(pose.select(1, 2).view({B, 1}), xyz.select(2, 0), xyz.select(2, 1));
      xyz = torch::stack({a, b, xyz.select(2, 2)}, 2);
    }
    parts.push_back(pe->forward(xyz / config.data.shift_x_m).transpose(1, 2));
  }
  return torch::cat(parts, 1);
}

PidlocOutput PidlocNetImpl::forward(const FrameBatch& batch) {
  const PidlocNetworkConfig& n = config.network;
  const std::vector<torch::Tensor> fg_maps = unet->forward(batch.ground);
  const std::vector<torch::Tensor> fs_maps = unet->forward(batch.satellite);
  const auto [ug, vg] = projectToGround(batch.points_camera, batch.K);
  const int64_t B = batch.size();
  // Ground features at the points' pixels of one level's map: they do not depend on the pose.
  auto ground_features = [&, ug = ug, vg = vg](const torch::Tensor& gmap) {
    const torch::Tensor sx = (gmap.size(3) / batch.image_size.select(1, 0)).view({B, 1});
    const torch::Tensor sy = (gmap.size(2) / batch.image_size.select(1, 1)).view({B, 1});
    return bilinearSample(gmap, (ug + 0.5) * sx - 0.5, (vg + 0.5) * sy - 0.5, false).value;
  };
  PidlocOutput out;
  torch::Tensor pose = batch.initial;
  const torch::Tensor r = range.to(pose.options());
  torch::Tensor fg;  // after the loop: the finest level's, which the covariance head reuses
  for (int l = 0; l < 3; ++l) {
    fg = ground_features(fg_maps[std::size_t(l)]);
    const double step = n.level_scale[std::size_t(l)];
    for (int it = 0; it < n.iterations; ++it) {
      const torch::Tensor features = pointFeatures(l, pose, fg, fs_maps[std::size_t(l)], batch);
      const torch::Tensor delta = heads[std::size_t(l)]->forward(features) * r * step;
      pose = applyDelta(pose, delta, n.update_frame == "vehicle").squeeze(1);
      out.iterations.push_back(pose);
    }
    out.levels.push_back(pose);
    if (n.detach_between_levels) pose = pose.detach();
  }
  if (covariance_head) {
    // Everything the head sees is detached: its NLL must not move the estimate or the features.
    const torch::Tensor features =
        pointFeatures(2, out.levels.back().detach(), fg.detach(), fs_maps[2].detach(), batch);
    out.log_sigma = covariance_head->forward(features.detach());
  }
  return out;
}

torch::Tensor mapCovariance(const PidlocOutput& output, const torch::Tensor& range,
                            const torch::Tensor& covariance_scale) {
  const torch::Tensor sigma = range.view({1, 3}) * torch::exp(output.log_sigma);  // [B, 3]
  const torch::Tensor yaw = output.levels.back().select(1, 2);
  const torch::Tensor c = torch::cos(yaw), s = torch::sin(yaw), zero = torch::zeros_like(yaw),
                      one = torch::ones_like(yaw);
  // Columns of J: the estimate's longitudinal and lateral axes in the map, and yaw.
  const torch::Tensor J =
      torch::stack({torch::stack({c, -s, zero}, 1), torch::stack({s, c, zero}, 1),
                    torch::stack({zero, zero, one}, 1)},
                   1);  // [B, 3, 3], rows x, y, yaw
  return J.matmul(torch::diag_embed(sigma.pow(2))).matmul(J.transpose(1, 2)) * covariance_scale;
}

}  // namespace pidloc::net
