// pidloc eval: single-frame localization metrics of a trained PIDLoc model under the
// cross-view protocol (the split's own initial-pose perturbations).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "apps/subcommands.h"
#include "frontend/io/atomic_file.h"
#include "frontend/io/data_error.h"
#include "frontend/pidloc/localizer.h"
#include "frontend/pidloc/trainer.h"

namespace pidloc::apps {
namespace {
struct EvalOptions {
  std::filesystem::path model, data, json, calibrate;
  std::string split = "test2";
  std::size_t max_frames = 0;
  int threads = 0;
};

void runEval(const EvalOptions& options) {
  PidlocLocalizer localizer = PidlocLocalizer::load(options.model);
  setPidlocThreads(options.threads > 0 ? options.threads : localizer.config().train.threads);
  std::vector<FrameError> errors =
      evaluatePidlocFrames(localizer, options.data, options.split, options.max_frames);
  if (!options.calibrate.empty()) {
    if (!localizer.hasCovariance()) {
      throw DataError(options.model.string(), "",
                      "a model with a covariance head (network.covariance_head) to calibrate");
    }
    // The errors were measured with the model's current scale; the new one replaces it.
    const double relative = meanMatchingCovarianceScale(errors);
    const double scale = localizer.covarianceScale() * relative;
    errors = withCovarianceScaled(std::move(errors), relative);
    localizer.setCovarianceScale(scale);
    localizer.save(options.calibrate);
    spdlog::info("covariance scale {:.4g} fitted on {} frames of '{}'; calibrated model: {}", scale,
                 errors.size(), options.split, options.calibrate.string());
  }
  const std::string json = toJson(summarize(errors));
  writeFileAtomically(options.json, json);
  std::cout << json;
}
}  // namespace

CLI::App* registerEval(CLI::App& program) {
  auto options = std::make_shared<EvalOptions>();
  CLI::App* command =
      program.add_subcommand("eval", "Evaluate a PIDLoc model on a cross-view split");
  command->add_option("--model", options->model, "checkpoint (model.pt or last.pt)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--data", options->data, "cross-view data folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--split", options->split, "split name: <data>/<split>_files.txt")
      ->capture_default_str();
  command->add_option("--json", options->json, "metrics JSON to write")->required();
  command->add_option("--max-frames", options->max_frames,
                      "evaluate only the first N frames (0: all)");
  command->add_option("--calibrate", options->calibrate,
                      "fit the covariance scale on this split (mean NEES = 3) and write the "
                      "calibrated model here; the JSON then reports the calibrated covariance");
  command->add_option("--threads", options->threads,
                      "CPU threads (default: the model's train.threads)");
  command->callback([options] { runEval(*options); });
  return command;
}

}  // namespace pidloc::apps
