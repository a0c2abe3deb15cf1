#include "pidloc/frontend/pidloc/internal/network.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "pidloc/frontend/io/data_error.h"

namespace pidloc::net {
namespace F = torch::nn::functional;
using torch::indexing::Slice;

FrameBatch FrameBatch::to(const torch::Device& device) const {
  FrameBatch b;
  b.ground = ground.to(device);
  b.satellite = satellite.to(device);
  b.points_camera = points_camera.to(device);
  b.points_vehicle = points_vehicle.to(device);
  b.K = K.to(device);
  b.image_size = image_size.to(device);
  b.tile = tile.to(device);
  b.initial = initial.to(device);
  b.ground_truth = ground_truth.to(device);
  return b;
}

namespace {
torch::Tensor imageTensor(const cv::Mat& m) {
  // HWC float -> CHW; clone because the Mat's memory is not ours.
  cv::Mat c = m.isContinuous() ? m : m.clone();
  return torch::from_blob(c.data, {c.rows, c.cols, 3}, torch::kFloat32).permute({2, 0, 1}).clone();
}
torch::Tensor pointsTensor(const std::vector<Eigen::Vector3f>& p) {
  torch::Tensor t = torch::empty({int64_t(p.size()), 3}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) a[long(i)][k] = p[i][k];
  return t;
}
torch::Tensor poseTensor(const Pose2& p) {
  return torch::tensor({float(p.x), float(p.y), float(p.yaw)}, torch::kFloat32);
}
}  // namespace

FrameBatch collate(const std::vector<PidlocFrame>& frames) {
  std::vector<torch::Tensor> g, s, pc, pv, k, is, tile, init, gt;
  for (const PidlocFrame& f : frames) {
    g.push_back(imageTensor(f.ground));
    s.push_back(imageTensor(f.satellite));
    pc.push_back(pointsTensor(f.points_camera));
    pv.push_back(pointsTensor(f.points_vehicle));
    torch::Tensor kt = torch::empty({3, 3}, torch::kFloat32);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) kt[r][c] = float(f.K(r, c));
    k.push_back(kt);
    is.push_back(torch::tensor({float(f.image_width), float(f.image_height)}));
    tile.push_back(torch::tensor({float(f.tile_size), float(f.metres_per_pixel)}));
    init.push_back(poseTensor(f.initial));
    gt.push_back(poseTensor(f.ground_truth));
  }
  FrameBatch b;
  b.ground = torch::stack(g);
  b.satellite = torch::stack(s);
  b.points_camera = torch::stack(pc);
  b.points_vehicle = torch::stack(pv);
  b.K = torch::stack(k);
  b.image_size = torch::stack(is);
  b.tile = torch::stack(tile);
  b.initial = torch::stack(init);
  b.ground_truth = torch::stack(gt);
  return b;
}

BilinearSample bilinearSample(const torch::Tensor& Fm, const torch::Tensor& u,
                              const torch::Tensor& v, bool derivatives) {
  const int64_t B = Fm.size(0), C = Fm.size(1), H = Fm.size(2), W = Fm.size(3), M = u.size(1);
  const torch::Tensor x0f = torch::floor(u).detach(), y0f = torch::floor(v).detach();
  // The fractional parts carry the gradient with respect to u and v (floor has none), so
  // autograd through this function gives exactly the analytic derivatives returned below.
  const torch::Tensor fx = (u - x0f).unsqueeze(1), fy = (v - y0f).unsqueeze(1);
  const torch::Tensor x0 = x0f.to(torch::kLong), y0 = y0f.to(torch::kLong);
  const torch::Tensor flat = Fm.reshape({B, C, H * W});
  auto corner = [&](const torch::Tensor& xi, const torch::Tensor& yi) {
    const torch::Tensor valid = (xi >= 0) & (xi < W) & (yi >= 0) & (yi < H);
    const torch::Tensor index =
        (yi.clamp(0, H - 1) * W + xi.clamp(0, W - 1)).unsqueeze(1).expand({B, C, M});
    return flat.gather(2, index) * valid.unsqueeze(1).to(Fm.scalar_type());
  };
  const torch::Tensor f00 = corner(x0, y0), f01 = corner(x0 + 1, y0);
  const torch::Tensor f10 = corner(x0, y0 + 1), f11 = corner(x0 + 1, y0 + 1);
  const torch::Tensor top = f00 + fx * (f01 - f00), bottom = f10 + fx * (f11 - f10);
  BilinearSample s;
  s.value = top + fy * (bottom - top);
  if (derivatives) {
    s.du = (1 - fy) * (f01 - f00) + fy * (f11 - f10);
    s.dv = bottom - top;
  }
  return s;
}

std::pair<torch::Tensor, torch::Tensor> rotateByYaw(const torch::Tensor& yaw,
                                                    const torch::Tensor& a,
                                                    const torch::Tensor& b) {
  const torch::Tensor c = torch::cos(yaw), s = torch::sin(yaw);
  return {c * a - s * b, s * a + c * b};
}

SatelliteProjection projectToSatellite(const torch::Tensor& points, const torch::Tensor& poses,
                                       const torch::Tensor& tile, bool derivatives) {
  const int64_t B = points.size(0);
  const torch::Tensor a = points.select(2, 0).unsqueeze(1), b = points.select(2, 1).unsqueeze(1);
  const torch::Tensor x = poses.select(2, 0).unsqueeze(2), y = poses.select(2, 1).unsqueeze(2);
  const auto [da, db] = rotateByYaw(poses.select(2, 2).unsqueeze(2), a, b);
  const torch::Tensor east = x + da, north = y + db;
  const torch::Tensor T = tile.select(1, 0).view({B, 1, 1}),
                      mpp = tile.select(1, 1).view({B, 1, 1});
  SatelliteProjection p;
  p.u = T / 2 + east / mpp;
  p.v = T / 2 - north / mpp;
  if (derivatives) {
    const torch::Tensor inv = (1.0 / mpp).expand_as(p.u), zero = torch::zeros_like(p.u);
    p.du_dp = torch::stack({inv, zero, -(north - y) / mpp}, -1);
    p.dv_dp = torch::stack({zero, -inv, -(east - x) / mpp}, -1);
  }
  return p;
}

std::pair<torch::Tensor, torch::Tensor> projectToGround(const torch::Tensor& points,
                                                        const torch::Tensor& K) {
  const torch::Tensor uvw = torch::matmul(points, K.transpose(1, 2));  // [B, N, 3]
  const torch::Tensor w = uvw.select(2, 2);
  return {uvw.select(2, 0) / w, uvw.select(2, 1) / w};
}

// ---------------------------------------------------------------------------------------------
UNetImpl::UNetImpl(const PidlocNetworkConfig& config) : normalize(config.normalize_features) {
  const std::vector<int>& widths = config.encoder_widths;
  const std::size_t L = widths.size();
  int64_t in = 3;
  for (std::size_t i = 0; i < L; ++i) {
    torch::nn::Sequential stage;
    if (i > 0) stage->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(2)));
    for (int j = 0; j < config.encoder_convs[i]; ++j) {
      torch::nn::Conv2d conv(torch::nn::Conv2dOptions(in, widths[i], 3).padding(1));
      stage->push_back(conv);
      stage->push_back(torch::nn::ReLU(torch::nn::ReLUOptions(true)));
      encoder_convs.push_back(conv);
      in = widths[i];
    }
    encoder.push_back(register_module(fmt::format("encoder{}", i), stage));
  }
  // decoder[j] fuses the upsampled map with encoder stage j (j = L-2 ... 0).
  decoder.resize(L - 1);
  int64_t up = widths[L - 1];
  std::vector<int64_t> map_widths{up};
  for (int j = int(L) - 2; j >= 0; --j) {
    torch::nn::Sequential stage;
    stage->push_back(
        torch::nn::Conv2d(torch::nn::Conv2dOptions(up + widths[j], widths[j], 3).padding(1)));
    stage->push_back(torch::nn::ReLU(torch::nn::ReLUOptions(true)));
    decoder[j] = register_module(fmt::format("decoder{}", j), stage);
    up = widths[j];
    map_widths.push_back(up);
  }
  for (int k = 0; k < 3; ++k) {
    const int64_t w = map_widths[map_widths.size() - 3 + k];
    heads.push_back(
        register_module(fmt::format("head{}", k),
                        torch::nn::Conv2d(torch::nn::Conv2dOptions(w, config.feature_dims[k], 1))));
  }
}

std::vector<torch::Tensor> UNetImpl::forward(const torch::Tensor& image) {
  std::vector<torch::Tensor> skips;
  torch::Tensor x = image;
  for (auto& stage : encoder) {
    x = stage->forward(x);
    skips.push_back(x);
  }
  std::vector<torch::Tensor> maps{x};
  for (int j = int(skips.size()) - 2; j >= 0; --j) {
    const auto& skip = skips[std::size_t(j)];
    x = F::interpolate(x, F::InterpolateFuncOptions()
                              .size(std::vector<int64_t>{skip.size(2), skip.size(3)})
                              .mode(torch::kBilinear)
                              .align_corners(false));
    x = decoder[std::size_t(j)]->forward(torch::cat({x, skip}, 1));
    maps.push_back(x);
  }
  std::vector<torch::Tensor> out;
  for (int k = 0; k < 3; ++k) {
    torch::Tensor f = heads[std::size_t(k)]->forward(maps[maps.size() - 3 + std::size_t(k)]);
    // Unit-length features make e(P) comparable across images, levels and styles.
    if (normalize) f = f / f.norm(2, 1, true).clamp_min(1e-6);
    out.push_back(f);
  }
  return out;
}

void UNetImpl::loadVgg16(const std::string& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw DataError(path, "", "a VGG-16 weight archive (torch::serialize / TorchScript)",
                    e.what_without_backtrace());
  }
  // torchvision's vgg16().features: every conv is followed by a ReLU, every stage by a pool.
  const std::vector<int> convs{2, 2, 3, 3, 3};
  int index = 0;
  std::size_t k = 0;
  torch::NoGradGuard no_grad;
  for (int n : convs) {
    for (int j = 0; j < n; ++j, index += 2, ++k) {
      for (const char* part : {"weight", "bias"}) {
        const std::string key = fmt::format("features_{}_{}", index, part);
        torch::Tensor t;
        if (!archive.try_read(key, t) && !archive.try_read(key, t, true)) {
          throw DataError(path, "key '" + key + "'", "a VGG-16 tensor", "no such key");
        }
        torch::Tensor& dst =
            std::string(part) == "weight" ? encoder_convs[k]->weight : encoder_convs[k]->bias;
        if (t.sizes() != dst.sizes()) {
          std::ostringstream want, got;
          want << dst.sizes();
          got << t.sizes();
          throw DataError(path, "key '" + key + "'", "shape " + want.str(), got.str());
        }
        dst.copy_(t);
      }
    }
    ++index;  // the max-pool
  }
}

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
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

namespace {
// Moves poses [B, 3] by deltas [B, K, 3] (or [B, 3]) expressed in the update frame.
torch::Tensor applyDelta(const torch::Tensor& pose, const torch::Tensor& delta,
                         bool vehicle_frame) {
  if (!vehicle_frame) return pose.unsqueeze(1) + (delta.dim() == 2 ? delta.unsqueeze(1) : delta);
  const torch::Tensor d = delta.dim() == 2 ? delta.unsqueeze(1) : delta;
  const auto [dx, dy] =
      rotateByYaw(pose.select(1, 2).view({-1, 1}), d.select(2, 0), d.select(2, 1));
  return torch::stack({pose.select(1, 0).view({-1, 1}) + dx, pose.select(1, 1).view({-1, 1}) + dy,
                       pose.select(1, 2).view({-1, 1}) + d.select(2, 2)},
                      2);
}
}  // namespace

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

torch::Device parseDevice(const std::string& name) {
  torch::Device device(name);
  if (device.is_cuda() && !torch::cuda::is_available()) {
    throw std::runtime_error("train.device is '" + name +
                             "' but this LibTorch has no CUDA device; use cpu");
  }
  return device;
}

}  // namespace pidloc::net
