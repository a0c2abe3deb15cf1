#pragma once
// Checkpoint archives (internal: torch types). See localizer.h for what they hold.

#include <torch/torch.h>

#include <filesystem>
#include <optional>

#include "pidloc/frontend/pidloc/internal/network.h"
#include "pidloc/frontend/pidloc/localizer.h"

namespace pidloc {

struct PidlocLocalizer::Impl {
  PidlocConfig config;
  torch::Device device{torch::kCPU};
  net::PidlocNet net{nullptr};
};

namespace net {

constexpr const char* kCheckpointFormat = "pidloc-checkpoint-1";

// Writes atomically (temporary file, then rename). `optimizer` may be null.
void saveCheckpoint(const std::filesystem::path& path, const PidlocConfig& config, PidlocNet& net,
                    torch::optim::Optimizer* optimizer, const TrainingProgress& progress);
// Loads weights (and optimizer state when given and present) into `net`, after checking the
// format and that the fingerprint equals config.fingerprint().
CheckpointInfo loadCheckpoint(const std::filesystem::path& path, const PidlocConfig& config,
                              PidlocNet& net, torch::optim::Optimizer* optimizer,
                              const torch::Device& device);

// Copies into `net` every parameter of the checkpoint at `path` (of its own stored
// configuration, any fingerprint) whose name and shape `net` has too: a run of one configuration
// starts from the features another one learned. Returns how many parameters were copied; none is a
// DataError naming the checkpoint.
std::size_t copyMatchingWeights(const std::filesystem::path& path, PidlocNet& net,
                                const torch::Device& device);

}  // namespace net
}  // namespace pidloc
