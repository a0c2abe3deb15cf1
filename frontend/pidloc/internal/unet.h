#pragma once
// The feature encoder shared by the ground image and the satellite tile.

#include <torch/torch.h>

#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/pidloc_config.h"

namespace pidloc::net {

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

}  // namespace pidloc::net
