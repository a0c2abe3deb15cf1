#include "pidloc/frontend/pidloc/localizer.h"

#include "pidloc/frontend/pidloc/internal/checkpoint.h"
#include "pidloc/io/data_error.h"

namespace pidloc {

namespace {
std::unique_ptr<PidlocLocalizer::Impl> makeImpl(const PidlocConfig& config) {
  auto impl = std::make_unique<PidlocLocalizer::Impl>();
  impl->config = config;
  impl->device = net::parseDevice(config.train.device);
  setPidlocThreads(config.train.threads);
  torch::manual_seed(config.train.seed);
  impl->net = net::PidlocNet(config);
  if (!config.network.pretrained.empty()) {
    if (config.network.encoder != "vgg16") {
      throw DataError(config.network.pretrained, "",
                      "network.encoder: vgg16 for pretrained weights");
    }
    impl->net->unet->loadVgg16(config.network.pretrained);
  }
  impl->net->to(impl->device);
  impl->net->eval();
  return impl;
}
}  // namespace

void setPidlocThreads(int threads) {
  if (threads > 0) torch::set_num_threads(threads);
}

PidlocLocalizer::PidlocLocalizer(const PidlocConfig& config) : impl_(makeImpl(config)) {}
PidlocLocalizer::PidlocLocalizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PidlocLocalizer::PidlocLocalizer(PidlocLocalizer&&) noexcept = default;
PidlocLocalizer& PidlocLocalizer::operator=(PidlocLocalizer&&) noexcept = default;
PidlocLocalizer::~PidlocLocalizer() = default;

PidlocConfig storedPidlocConfig(const std::filesystem::path& checkpoint) {
  return parsePidlocConfig(readCheckpointInfo(checkpoint).config_text,
                           checkpoint.string() + " (stored configuration)");
}

PidlocLocalizer PidlocLocalizer::load(const std::filesystem::path& checkpoint) {
  return load(checkpoint, storedPidlocConfig(checkpoint));  // that load clears `pretrained`
}

PidlocLocalizer PidlocLocalizer::load(const std::filesystem::path& checkpoint,
                                      const PidlocConfig& expected) {
  PidlocConfig config = expected;
  config.network.pretrained.clear();
  auto impl = makeImpl(config);
  net::loadCheckpoint(checkpoint, config, impl->net, nullptr, impl->device);
  impl->net->eval();
  return PidlocLocalizer(std::move(impl));
}

std::vector<PidlocResult> PidlocLocalizer::localize(const std::vector<PidlocFrame>& frames) const {
  torch::NoGradGuard no_grad;
  const net::FrameBatch batch = net::collate(frames).to(impl_->device);
  const net::PidlocOutput out = impl_->net->forward(batch);
  std::vector<torch::Tensor> levels;
  for (const torch::Tensor& t : out.levels) levels.push_back(t.to(torch::kCPU).to(torch::kDouble));
  torch::Tensor covariance;
  if (impl_->net->covariance_head) {
    covariance = net::mapCovariance(out, impl_->net->range, impl_->net->covariance_scale)
                     .to(torch::kCPU)
                     .to(torch::kDouble);
  }
  std::vector<PidlocResult> results(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (covariance.defined()) {
      auto a = covariance.accessor<double, 3>();
      Eigen::Matrix3d C;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) C(r, c) = a[long(i)][r][c];
      results[i].covariance = C;
    }
    for (const torch::Tensor& t : levels) {
      auto a = t.accessor<double, 2>();
      results[i].levels.push_back(Pose2{a[long(i)][0], a[long(i)][1], wrapAngle(a[long(i)][2])});
    }
    results[i].pose = results[i].levels.back();
  }
  return results;
}

PidlocResult PidlocLocalizer::localize(const PidlocFrame& frame) const {
  return localize(std::vector<PidlocFrame>{frame}).front();
}

void PidlocLocalizer::save(const std::filesystem::path& checkpoint) const {
  net::saveCheckpoint(checkpoint, impl_->config, impl_->net, nullptr, TrainingProgress{});
}

bool PidlocLocalizer::hasCovariance() const {
  return bool(impl_->net->covariance_head);
}

double PidlocLocalizer::covarianceScale() const {
  return impl_->net->covariance_scale.item<double>();
}

void PidlocLocalizer::setCovarianceScale(double scale) {
  torch::NoGradGuard g;
  impl_->net->covariance_scale.fill_(scale);
}

const PidlocConfig& PidlocLocalizer::config() const {
  return impl_->config;
}

std::size_t PidlocLocalizer::parameterCount() const {
  std::size_t n = 0;
  for (const torch::Tensor& p : impl_->net->parameters()) n += std::size_t(p.numel());
  return n;
}

}  // namespace pidloc
