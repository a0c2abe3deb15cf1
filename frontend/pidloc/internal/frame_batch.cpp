#include "pidloc/frontend/pidloc/internal/frame_batch.h"

#include <stdexcept>

namespace pidloc::net {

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

torch::Device parseDevice(const std::string& name) {
  torch::Device device(name);
  if (device.is_cuda() && !torch::cuda::is_available()) {
    throw std::runtime_error("train.device is '" + name +
                             "' but this LibTorch has no CUDA device; use cpu");
  }
  return device;
}

}  // namespace pidloc::net
