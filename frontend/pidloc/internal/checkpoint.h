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

}  // namespace net
}  // namespace pidloc
