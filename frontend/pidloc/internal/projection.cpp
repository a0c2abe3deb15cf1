#include "pidloc/frontend/pidloc/internal/projection.h"

namespace pidloc::net {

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

}  // namespace pidloc::net
