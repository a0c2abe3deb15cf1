// pidloc train: trains the PIDLoc network on a cross-view layout (configs/pidloc_cpu.yaml), and
// draws the loss curve of <train.out>/train_log.csv as <train.out>/loss.png. Started by a
// launcher that sets RANK, WORLD_SIZE, MASTER_ADDR and MASTER_PORT (torchrun,
// scripts/train_distributed.sh), it is one rank of a data-parallel job; rank 0 writes.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "apps/subcommands.h"
#include "pidloc/eval/plot_canvas.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/frontend/training/launch_environment.h"
#include "pidloc/frontend/training/trainer.h"
#include "pidloc/io/image.h"
#include "pidloc/io/text.h"

namespace pidloc::apps {
namespace {
struct TrainOptions {
  std::filesystem::path config;
  bool resume = false;
  std::string data, out;
};

// The loss against the step, from the log the trainer appends to (a resumed run continues it).
void writeLossPlot(const std::filesystem::path& log_path, const std::filesystem::path& png,
                   const std::string& title) {
  eval::PlotSeries loss;
  loss.label = "mean loss over the last train.log_every steps";
  loss.color = eval::seriesColor(0);
  const std::string text = readTextFile(log_path);
  for (const TextLine& line : splitLines(text)) {
    // The header: step,epoch,loss,samples_per_s,elapsed_s.
    if (line.number == 1 || isBlank(line.text)) continue;
    std::string fields(line.text);
    std::replace(fields.begin(), fields.end(), ',', ' ');
    const std::vector<double> row =
        parseDoubles(fields, 5, log_path.string(), lineName(line.number));
    loss.points.emplace_back(row[0], row[2]);
  }
  if (loss.points.size() < 2) return;  // nothing to draw yet
  eval::PlotSpec spec;
  spec.title = title;
  spec.x_label = "step";
  spec.y_label = "loss (L1 over levels: m of x, y + deg of yaw)";
  spec.y_from_zero = true;
  spec.series.push_back(std::move(loss));
  writeImage(png, eval::renderLinePlot(spec));
}

void runTrain(const TrainOptions& options) {
  PidlocConfig config = loadPidlocConfig(options.config);
  // Paths are not part of the fingerprint, so overriding them keeps --resume valid.
  if (!options.data.empty()) config.data.root = options.data;
  if (!options.out.empty()) config.train.out = options.out;
  const LaunchEnvironment launch = readLaunchEnvironment();
  if (launch.distributed()) {
    // The other ranks say only what goes wrong, and say who they are.
    spdlog::set_pattern(fmt::format("[%H:%M:%S.%e] [rank {}] [%l] %v", launch.rank));
    if (launch.rank != 0) spdlog::set_level(spdlog::level::warn);
  }
  spdlog::info("pidloc train: {} (fingerprint {}), {} rank(s) of {} thread(s)",
               options.config.string(), config.fingerprint(), launch.world_size,
               config.train.threads);
  const TrainSummary s = trainPidloc(config, options.resume, launch);
  if (launch.rank != 0) return;
  spdlog::info("{} steps, {} epochs, last loss {:.3f}, {:.2f} samples/s; checkpoint {}", s.steps,
               s.epochs_completed, s.last_loss, s.samples_per_second, s.checkpoint.string());
  const std::filesystem::path out(config.train.out);
  writeLossPlot(out / "train_log.csv", out / "loss.png",
                "Training loss, " + options.config.filename().string());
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
