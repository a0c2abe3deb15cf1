#pragma once
// A batch of PIDLoc frames as tensors, and the device they run on. Internal to frontend/pidloc
// (it pulls in torch/torch.h), like every header of internal/.

#include <torch/torch.h>

#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/frame.h"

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

// "cpu" or "cuda[:i]"; an error naming train.device where this LibTorch has no CUDA.
torch::Device parseDevice(const std::string& name);

}  // namespace pidloc::net
