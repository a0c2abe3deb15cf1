#include "pidloc/frontend/pidloc/internal/unet.h"

#include <fmt/format.h>

#include <sstream>

#include "pidloc/io/data_error.h"

namespace pidloc::net {
namespace F = torch::nn::functional;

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

}  // namespace pidloc::net
