#include "pidloc/frontend/pidloc/internal/checkpoint.h"

#include <fmt/format.h>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"

namespace pidloc {
namespace net {
namespace {

torch::serialize::InputArchive openArchive(const std::filesystem::path& path,
                                           const torch::Device& device) {
  if (!std::filesystem::exists(path))
    throw DataError(path.string(), "", "a PIDLoc checkpoint", "no such file");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string(), device);
  } catch (const c10::Error& e) {
    throw DataError(path.string(), "", "a PIDLoc checkpoint (torch archive)",
                    e.what_without_backtrace());
  }
  return archive;
}

std::string readText(torch::serialize::InputArchive& archive, const std::filesystem::path& path,
                     const std::string& key) {
  c10::IValue v;
  if (!archive.try_read(key, v) || !v.isString()) {
    throw DataError(path.string(), "key '" + key + "'", "a PIDLoc checkpoint entry", "none");
  }
  return v.toStringRef();
}

long long readInt(torch::serialize::InputArchive& archive, const std::string& key) {
  c10::IValue v;
  return archive.try_read(key, v) && v.isInt() ? v.toInt() : 0;
}

CheckpointInfo readInfo(torch::serialize::InputArchive& archive,
                        const std::filesystem::path& path) {
  const std::string format = readText(archive, path, "format");
  if (format != kCheckpointFormat) {
    throw DataError(path.string(), "key 'format'", kCheckpointFormat, format);
  }
  CheckpointInfo info;
  info.fingerprint = readText(archive, path, "fingerprint");
  info.config_text = readText(archive, path, "config");
  info.epoch = readInt(archive, "epoch");
  info.step = readInt(archive, "step");
  info.samples = readInt(archive, "samples");
  info.world_size = std::max(1, int(readInt(archive, "world_size")));
  torch::serialize::InputArchive opt;
  info.has_optimizer = archive.try_read("optimizer", opt);
  return info;
}

}  // namespace

void saveCheckpoint(const std::filesystem::path& path, const PidlocConfig& config, PidlocNet& net,
                    torch::optim::Optimizer* optimizer, const TrainingProgress& progress) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("fingerprint", c10::IValue(config.fingerprint()));
  archive.write("config", c10::IValue(config.source_text));
  archive.write("epoch", c10::IValue(int64_t(progress.epoch)));
  archive.write("step", c10::IValue(int64_t(progress.step)));
  archive.write("samples", c10::IValue(int64_t(progress.samples)));
  archive.write("world_size", c10::IValue(int64_t(progress.world_size)));
  torch::serialize::OutputArchive model;
  net->save(model);
  archive.write("model", model);
  if (optimizer) {
    torch::serialize::OutputArchive opt;
    optimizer->save(opt);
    archive.write("optimizer", opt);
  }
  writeThroughTemporary(path,
                        [&](const std::filesystem::path& tmp) { archive.save_to(tmp.string()); });
}

CheckpointInfo loadCheckpoint(const std::filesystem::path& path, const PidlocConfig& config,
                              PidlocNet& net, torch::optim::Optimizer* optimizer,
                              const torch::Device& device) {
  torch::serialize::InputArchive archive = openArchive(path, device);
  const CheckpointInfo info = readInfo(archive, path);
  if (info.fingerprint != config.fingerprint()) {
    throw DataError(
        path.string(), "key 'fingerprint'",
        fmt::format("a checkpoint of this configuration (fingerprint {}); it was made with "
                    "another network or input configuration",
                    config.fingerprint()),
        info.fingerprint);
  }
  torch::serialize::InputArchive model;
  if (!archive.try_read("model", model))
    throw DataError(path.string(), "key 'model'", "network weights", "none");
  try {
    net->load(model);
  } catch (const c10::Error& e) {
    throw DataError(path.string(), "key 'model'", "weights matching the network",
                    e.what_without_backtrace());
  }
  if (optimizer && info.has_optimizer) {
    torch::serialize::InputArchive opt;
    archive.try_read("optimizer", opt);
    optimizer->load(opt);
  }
  return info;
}

std::size_t copyMatchingWeights(const std::filesystem::path& path, PidlocNet& net,
                                const torch::Device& device) {
  // The source is rebuilt from the configuration it stores, so its fingerprint check passes and
  // its tensors keep their names; only then are they compared with the new network's.
  PidlocConfig source_config = storedPidlocConfig(path);
  source_config.network.pretrained.clear();
  PidlocNet source(source_config);
  source->to(device);
  loadCheckpoint(path, source_config, source, nullptr, device);
  // Parameters only: the buffers (the shift range, the covariance scale) follow from the
  // configuration and the calibration of the source, not from what it learned.
  const torch::OrderedDict<std::string, torch::Tensor> tensors = source->named_parameters();

  torch::NoGradGuard no_grad;
  std::size_t copied = 0;
  const auto copy = [&](const std::string& name, torch::Tensor& target) {
    const torch::Tensor* from = tensors.find(name);
    if (from == nullptr || from->sizes() != target.sizes()) return;
    target.copy_(*from);
    ++copied;
  };
  for (auto& p : net->named_parameters()) copy(p.key(), p.value());
  if (copied == 0) {
    throw DataError(path.string(), "key 'model'",
                    "a checkpoint sharing at least one parameter (name and shape) with the network "
                    "of this configuration (train.init_from)",
                    "none shared");
  }
  return copied;
}

}  // namespace net

CheckpointInfo readCheckpointInfo(const std::filesystem::path& path) {
  torch::serialize::InputArchive archive = net::openArchive(path, torch::kCPU);
  return net::readInfo(archive, path);
}

}  // namespace pidloc
