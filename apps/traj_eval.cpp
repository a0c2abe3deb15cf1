// pidloc traj-eval: trajectory metrics of one or more estimates against ground truth.
//
//   pidloc traj-eval --gt GT --est EST [--align none|se3|sim3] [--delta N] [--format kitti|tum]
//                    --json OUT.json [--plot DIR] [--markdown T.md] [--csv T.csv] [--strict]
//
// Every output is written, or none (io/atomic_file.h's writeFilesAtomically). With timestamps, an
// estimate scored only in part (poses without a partner, or pairs that cover under 99 % of the
// ground truth's time span) is warned about with the counts; --strict makes it an error.
//
// Batch forms, for the tables papers print:
//   --est repeated (with optional --name per --est): several estimates of one ground truth;
//   --batch LIST.txt: lines "name gt est" (relative paths from the list's folder).
// A batch writes one combined JSON, an object keyed by entry name whose values hold the
// single-run keys plus "gt" and "est"; --markdown and --csv write the table.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/subcommands.h"
#include "pidloc/eval/batch_list.h"
#include "pidloc/eval/trajectory_evaluation.h"
#include "pidloc/eval/trajectory_plots.h"
#include "pidloc/eval/trajectory_report.h"
#include "pidloc/io/atomic_file.h"
#include "pidloc/io/trajectory.h"

namespace pidloc::apps {
namespace {
namespace fs = std::filesystem;

struct TrajEvalOptions {
  std::string ground_truth;
  std::vector<std::string> estimates;
  std::vector<std::string> names;
  std::string batch;
  std::string alignment = "none";
  int delta = 1;
  bool rpe_all_pairs = false;
  std::string format;
  double max_time_difference = 0.01;
  std::string json;
  std::string markdown;
  std::string csv;
  std::string plot_folder;
  bool strict = false;
};

// --name given for each --est, else the file stems; the paths themselves when stems collide
// (run1/traj.txt, run2/traj.txt), so that no two rows share a name.
std::vector<std::string> estimateNames(const TrajEvalOptions& options) {
  if (!options.names.empty()) {
    if (options.names.size() != options.estimates.size()) {
      throw CLI::ValidationError(
          "--name", "give one --name per --est (" + std::to_string(options.names.size()) +
                        " names, " + std::to_string(options.estimates.size()) + " estimates)");
    }
    if (std::set<std::string>(options.names.begin(), options.names.end()).size() !=
        options.names.size()) {
      throw CLI::ValidationError("--name", "names must differ");
    }
    return options.names;
  }
  std::vector<std::string> stems;
  for (const std::string& path : options.estimates) stems.push_back(fs::path(path).stem().string());
  if (std::set<std::string>(stems.begin(), stems.end()).size() == stems.size()) return stems;
  return options.estimates;
}

std::vector<eval::BatchEntry> entriesFrom(const TrajEvalOptions& options) {
  if (!options.batch.empty()) return eval::readBatchList(options.batch);
  if (options.ground_truth.empty() || options.estimates.empty()) {
    throw CLI::RequiredError("--gt and --est (or --batch LIST)");
  }
  const std::vector<std::string> names = estimateNames(options);
  std::vector<eval::BatchEntry> entries;
  for (std::size_t i = 0; i < options.estimates.size(); ++i) {
    entries.push_back({names[i], options.ground_truth, options.estimates[i]});
  }
  return entries;
}

// Reads each file once, however many entries share it (one ground truth, many estimates).
class TrajectoryCache {
 public:
  explicit TrajectoryCache(std::optional<TrajectoryFormat> format) : format_(format) {}
  const Trajectory& get(const fs::path& path) {
    auto found = loaded_.find(path.string());
    if (found == loaded_.end()) {
      found = loaded_.emplace(path.string(), readTrajectory(path, format_)).first;
    }
    return found->second;
  }

 private:
  std::optional<TrajectoryFormat> format_;
  std::map<std::string, Trajectory> loaded_;
};

// The plots as pending files: one picture pair per ground truth, holding every estimate of it.
std::vector<PendingFile> plots(const fs::path& folder, const std::vector<eval::BatchEntry>& entries,
                               const std::vector<eval::NamedEvaluation>& results,
                               TrajectoryCache& cache) {
  std::vector<PendingFile> files;
  std::vector<std::string> ground_truths;
  for (const eval::BatchEntry& e : entries) {
    const std::string gt = e.ground_truth.string();
    if (std::find(ground_truths.begin(), ground_truths.end(), gt) == ground_truths.end()) {
      ground_truths.push_back(gt);
    }
  }
  for (const std::string& gt : ground_truths) {
    std::vector<eval::LabelledPositions> estimates;
    std::vector<eval::ErrorCurve> curves;
    std::string first_name;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].ground_truth.string() != gt) continue;
      if (first_name.empty()) first_name = results[i].name;
      const eval::TrajectoryEvaluation& e = results[i].evaluation;
      estimates.push_back({results[i].name, eval::positionsOf(e.ape.aligned_estimate)});
      curves.push_back(
          {results[i].name, eval::travelledDistances(e.pairs.ground_truth), e.ape.errors});
    }
    const std::string prefix = ground_truths.size() == 1 ? "" : first_name + "_";
    const std::string alignment(eval::alignmentName(results.front().evaluation.alignment));
    const std::string title = fs::path(gt).filename().string() + " (align " + alignment + ")";
    const std::vector<Eigen::Vector3d> truth = eval::positionsOf(cache.get(gt).poses);
    files.push_back({folder / (prefix + "trajectory.png"), [=](const fs::path& at) {
                       eval::writeBirdsEyePlot(at, truth, estimates, title);
                     }});
    files.push_back({folder / (prefix + "ape_over_distance.png"), [=](const fs::path& at) {
                       eval::writeErrorOverDistancePlot(at, curves, "APE over distance, " + title);
                     }});
  }
  return files;
}

void runTrajEval(const TrajEvalOptions& options) {
  const bool batch = !options.batch.empty() || options.estimates.size() > 1;
  const std::vector<eval::BatchEntry> entries = entriesFrom(options);

  eval::TrajectoryEvaluationOptions settings;
  settings.alignment = *eval::parseAlignment(options.alignment);  // IsMember checked it
  settings.rpe.delta = static_cast<std::size_t>(options.delta);
  settings.rpe.all_pairs = options.rpe_all_pairs;
  settings.max_time_difference = options.max_time_difference;
  std::optional<TrajectoryFormat> format;
  if (!options.format.empty()) format = parseTrajectoryFormat(options.format);

  TrajectoryCache cache(format);
  std::vector<eval::NamedEvaluation> results;
  for (const eval::BatchEntry& entry : entries) {
    const Trajectory& gt = cache.get(entry.ground_truth);
    const Trajectory& est = cache.get(entry.estimate);
    try {
      results.push_back({entry.name, eval::evaluateTrajectory(gt, est, settings)});
    } catch (const std::invalid_argument& e) {
      // The library names the counts; the files are known only here.
      throw std::runtime_error(entry.ground_truth.string() + " vs " + entry.estimate.string() +
                               ": " + e.what());
    }
    for (const std::string& warning : results.back().evaluation.warnings) {
      spdlog::warn("{}: {}", entry.name, warning);
    }
    if (options.strict) {
      const std::vector<std::string> incomplete =
          eval::incompleteWarnings(results.back().evaluation);
      if (!incomplete.empty()) {
        throw std::runtime_error(entry.ground_truth.string() + " vs " + entry.estimate.string() +
                                 ": " + incomplete.front() + " (--strict)");
      }
    }
  }

  nlohmann::json json;
  if (!batch) {
    json = eval::evaluationToJson(results.front().evaluation);
    std::cout << "traj-eval: " << eval::evaluationSummary(results.front().evaluation) << "\n";
  } else {
    json = nlohmann::json::object();
    for (std::size_t i = 0; i < results.size(); ++i) {
      nlohmann::json entry = eval::evaluationToJson(results[i].evaluation);
      entry["gt"] = entries[i].ground_truth.string();
      entry["est"] = entries[i].estimate.string();
      json[results[i].name] = std::move(entry);
      std::cout << results[i].name << ": " << eval::evaluationSummary(results[i].evaluation)
                << "\n";
    }
    std::cout << "\n" << eval::markdownTable(results);
  }
  // Every output or none: a JSON whose table failed to write would pass for a whole run.
  std::vector<PendingFile> outputs{PendingFile::text(options.json, json.dump(2) + "\n")};
  if (!options.markdown.empty())
    outputs.push_back(PendingFile::text(options.markdown, eval::markdownTable(results)));
  if (!options.csv.empty())
    outputs.push_back(PendingFile::text(options.csv, eval::csvTable(results)));
  if (!options.plot_folder.empty()) {
    for (PendingFile& plot : plots(options.plot_folder, entries, results, cache))
      outputs.push_back(std::move(plot));
  }
  writeFilesAtomically(outputs);
}
}  // namespace

CLI::App* registerTrajEval(CLI::App& program) {
  auto options = std::make_shared<TrajEvalOptions>();
  CLI::App* command = program.add_subcommand(
      "traj-eval", "Trajectory metrics: APE, RPE and KITTI segment errors against ground truth");

  CLI::Option* gt = command
                        ->add_option("--gt", options->ground_truth,
                                     "ground-truth trajectory, KITTI or TUM (detected)")
                        ->check(CLI::ExistingFile);
  CLI::Option* est = command
                         ->add_option("--est", options->estimates,
                                      "estimated trajectory; repeat it to compare several "
                                      "against one --gt")
                         ->check(CLI::ExistingFile);
  CLI::Option* name =
      command->add_option("--name", options->names,
                          "a name for each --est, for the tables and legends (default: file stem)");
  command
      ->add_option("--batch", options->batch,
                   "list file, one evaluation a line: \"name gt est\" (relative paths from the "
                   "list's folder)")
      ->check(CLI::ExistingFile)
      ->excludes(gt)
      ->excludes(est)
      ->excludes(name);
  command
      ->add_option("--align", options->alignment,
                   "alignment of the estimate before measuring: none, se3 or sim3 (with scale)")
      ->check(CLI::IsMember({"none", "se3", "sim3"}))
      ->capture_default_str();
  command->add_option("--delta", options->delta, "RPE frame delta")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_flag("--rpe-all-pairs", options->rpe_all_pairs,
                    "RPE over every pair (i, i+delta) instead of evo's non-overlapping pairs");
  command->add_option("--format", options->format, "trajectory format (default: detected)")
      ->check(CLI::IsMember({"kitti", "tum"}));
  command
      ->add_option("--max-time-diff", options->max_time_difference,
                   "seconds within which TUM timestamps of gt and est are associated")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->add_option("--json", options->json, "metrics JSON to write")->required();
  command->add_option("--markdown", options->markdown, "table of the results as Markdown");
  command->add_option("--csv", options->csv, "table of the results as CSV");
  command->add_option("--plot", options->plot_folder,
                      "folder for PNG plots (bird's-eye trajectory, APE over distance)");

  command->add_flag("--strict", options->strict,
                    "fail when an estimate is scored only in part (estimate poses without a "
                    "ground-truth partner, or pairs covering < 99 % of the ground truth's span)");
  command->callback([options] { runTrajEval(*options); });
  return command;
}

}  // namespace pidloc::apps
