#pragma once
// The PIDLoc network in LibTorch. Internal: only frontend/pidloc sources, its tests and its
// benchmark include this header (it pulls in torch/torch.h); everything else uses localizer.h.
//
// Pose p = (x, y, yaw): vehicle (IMU) pose in the tile frame, East / North metres from the tile
// centre, yaw in radians counter-clockwise from East (see frame_loader.h).

#include <torch/torch.h>

#include <utility>
#include <vector>

#include "pidloc/frontend/pidloc/frame_loader.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"

namespace pidloc::net {

// A batch of frames as tensors, all float32.
struct FrameBatch {
  torch::Tensor ground;          // [B, 3, Hg, Wg] normalised RGB
  torch::Tensor satellite;       // [B, 3, S, S]
  torch::Tensor points_camera;   // [B, N, 3] rectified camera-2 frame
  torch::Tensor points_vehicle;  // [B, N, 3] IMU frame
  torch::Tensor K;               // [B, 3, 3] at the original image size
  torch::Tensor image_size;      // [B, 2] original (width, height), pixels
  torch::Tensor tile;            // [B, 2] original tile (size in pixels, metres per pixel)
  torch::Tensor initial;         // [B, 3]
  torch::Tensor ground_truth;    // [B, 3]

  FrameBatch to(const torch::Device& device) const;
  int64_t size() const { return ground.size(0); }
};

FrameBatch collate(const std::vector<PidlocFrame>& frames);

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

// The shared U-Net: encoder stages (3x3 conv + ReLU, max-pool between stages), a decoder that
// upsamples and concatenates the skip connections, 1x1 heads at the three finest scales.
struct UNetImpl : torch::nn::Module {
  explicit UNetImpl(const PidlocNetworkConfig& config);
  std::vector<torch::Tensor> forward(const torch::Tensor& image);  // 3 maps, coarse to fine
  // Copies VGG-16 convolution weights from an archive (see localizer.h for its format).
  void loadVgg16(const std::string& path);

  std::vector<torch::nn::Sequential> encoder;
  std::vector<torch::nn::Conv2d> encoder_convs;  // in VGG order, for loading weights
  std::vector<torch::nn::Sequential> decoder;
  std::vector<torch::nn::Conv2d> heads;
  bool normalize = true;
};
TORCH_MODULE(UNet);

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

// Sum over levels of the batch-mean L1 pose error: |dx| + |dy| in metres plus
// yaw_weight * |dyaw| in degrees (wrapped).
torch::Tensor pidlocLoss(const PidlocOutput& output, const torch::Tensor& ground_truth,
                         double yaw_weight);

// The covariance head's Gaussian NLL for the final level (see CovarianceHead), batch mean.
torch::Tensor covarianceNll(const PidlocOutput& output, const torch::Tensor& ground_truth,
                            const torch::Tensor& range);

// Map-frame covariances [B, 3, 3] (x, y, yaw) of the final estimates, scaled by
// covariance_scale.
torch::Tensor mapCovariance(const PidlocOutput& output, const torch::Tensor& range,
                            const torch::Tensor& covariance_scale);

torch::Device parseDevice(const std::string& name);

}  // namespace pidloc::net
