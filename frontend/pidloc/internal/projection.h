#pragma once
// The network's geometry: where a LiDAR point lands in the satellite tile and in the camera
// image for a pose, bilinear sampling of feature maps there (with the analytic derivatives the D
// branch needs), and the pose update. Pose p = (x, y, yaw) as in network.h.

#include <torch/torch.h>

#include <utility>

namespace pidloc::net {

// Bilinear sampling of F [B, C, H, W] at pixel coordinates u, v [B, M] of that map (pixel
// centres at integers), zero outside the map like grid_sample's zero padding. With
// `derivatives`, also the analytic derivatives dF/du and dF/dv of the bilinear interpolant.
struct BilinearSample {
  torch::Tensor value, du, dv;  // [B, C, M]
};
BilinearSample bilinearSample(const torch::Tensor& F, const torch::Tensor& u,
                              const torch::Tensor& v, bool derivatives);

// (a, b) turned counter-clockwise by yaw: (cos(yaw) a - sin(yaw) b, sin(yaw) a + cos(yaw) b),
// broadcasting. The one rotation of the network (points to the map, updates to the map, errors
// into the estimate's frame with -yaw).
std::pair<torch::Tensor, torch::Tensor> rotateByYaw(const torch::Tensor& yaw,
                                                    const torch::Tensor& a, const torch::Tensor& b);

// Parallel projection of vehicle-frame points into the original tile for poses [B, K, 3]:
// u = T/2 + E/mpp, v = T/2 - N/mpp with (E, N) = R(yaw) (a, b) + (x, y). Returns u, v [B, K, N]
// and, when asked, their derivatives with respect to (x, y, yaw) as [B, K, N, 3].
struct SatelliteProjection {
  torch::Tensor u, v, du_dp, dv_dp;
};
SatelliteProjection projectToSatellite(const torch::Tensor& points_vehicle,
                                       const torch::Tensor& poses, const torch::Tensor& tile,
                                       bool derivatives);

// Pinhole projection of camera-frame points [B, N, 3] with K [B, 3, 3]: u, v [B, N].
std::pair<torch::Tensor, torch::Tensor> projectToGround(const torch::Tensor& points_camera,
                                                        const torch::Tensor& K);

// Converts original-image pixel coordinates into those of a feature map `map_size` wide whose
// image was `original_size` wide: both cover the same extent, pixel centres at integers.
inline torch::Tensor toLevelPixels(const torch::Tensor& u, const torch::Tensor& original_size,
                                   int64_t map_size) {
  return (u + 0.5) * (double(map_size) / original_size) - 0.5;
}

// Moves poses [B, 3] by deltas [B, K, 3] (or [B, 3]) expressed in the update frame: the
// vehicle's (deltas turned by each pose's yaw) when `vehicle_frame`, else the map's. [B, K, 3].
torch::Tensor applyDelta(const torch::Tensor& pose, const torch::Tensor& delta, bool vehicle_frame);

}  // namespace pidloc::net
