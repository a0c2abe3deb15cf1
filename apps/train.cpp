// pidloc train: trains the PIDLoc network on a cross-view layout (configs/pidloc_cpu.yaml).
#include <spdlog/spdlog.h>

#include <filesystem>

#include "apps/subcommands.h"
#include "frontend/pidloc/pidloc_config.h"
#include "frontend/pidloc/trainer.h"

namespace pidloc::apps {
namespace {
struct TrainOptions {
  std::filesystem::path config;
  bool resume = false;
  std::string data, out;
};

void runTrain(const TrainOptions& options) {
  PidlocConfig config = loadPidlocConfig(options.config);
  // Paths are not part of the fingerprint, so overriding them keeps --resume valid.
  if (!options.data.empty()) config.data.root = options.data;
  if (!options.out.empty()) config.train.out = options.out;
  spdlog::info("pidloc train: {} (fingerprint {})", options.config.string(), config.fingerprint());
  const TrainSummary s = trainPidloc(config, options.resume);
  spdlog::info("{} steps, {} epochs, last loss {:.3f}, {:.2f} samples/s; checkpoint {}", s.steps,
               s.epochs_completed, s.last_loss, s.samples_per_second, s.checkpoint.string());
}
}  // namespace

CLI::App* registerTrain(CLI::App& program) {
  auto options = std::make_shared<TrainOptions>();
  CLI::App* command =
      program.add_subcommand("train", "Train the PIDLoc network (checkpoints, resumable)");
  command->add_option("--config", options->config, "training configuration (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_flag("--resume", options->resume, "continue from <train.out>/last.pt");
  command->add_option("--data", options->data, "cross-view data folder (overrides data.root)");
  command->add_option("--out", options->out, "checkpoint folder (overrides train.out)");
  command->callback([options] { runTrain(*options); });
  return command;
}

}  // namespace pidloc::apps
