// pidloc eval: single-frame localization metrics of a trained PIDLoc model under the
// cross-view protocol (the split's own initial-pose perturbations); with --plot also the
// recall curves behind the @1 m / @5 m figures and the per-frame errors; with --refine-with a
// cascade of models, each starting from the estimate of the one before; with --search-radius a
// search of the first model's starts (start_search.h).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/count_validator.h"
#include "apps/subcommands.h"
#include "pidloc/eval/plot_canvas.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/training/trainer.h"
#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/image.h"

namespace pidloc::apps {
namespace {
struct EvalOptions {
  std::filesystem::path model, data, json, calibrate, plot;
  std::vector<std::filesystem::path> refine_with;  // later stages of a cascade, in order
  std::string split = "test2";
  std::string tiles;           // empty: the model's data.tiles
  std::string point_sampling;  // empty: the model's data.point_sampling
  std::size_t max_frames = 0;
  int threads = 0;
  StartSearch search;  // the first model's starts (start_search.h)
};

// Recall against the limit, 0..limit_max in 200 steps, one curve per kind of error.
void writeRecallPlot(const std::filesystem::path& path, const std::string& title,
                     const std::string& x_label, double limit_max,
                     const std::vector<std::pair<std::string, std::vector<double>>>& curves) {
  eval::PlotSpec spec;
  spec.title = title;
  spec.x_label = x_label;
  spec.y_label = "recall (fraction of frames below the limit)";
  spec.y_from_zero = true;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    eval::PlotSeries series;
    series.label = curves[c].first;
    series.color = eval::seriesColor(c);
    for (int k = 0; k <= 200; ++k) {
      const double limit = limit_max * k / 200.0;
      series.points.emplace_back(limit, recall(curves[c].second, limit));
    }
    spec.series.push_back(std::move(series));
  }
  writeImage(path, eval::renderLinePlot(spec));
}

void writePlots(const std::filesystem::path& dir, const std::vector<FrameError>& errors,
                const std::string& split) {
  std::filesystem::create_directories(dir);
  std::vector<double> position, lateral, longitudinal, yaw;
  for (const FrameError& e : errors) {
    position.push_back(e.position_m);
    lateral.push_back(e.lateral_m);
    longitudinal.push_back(e.longitudinal_m);
    yaw.push_back(e.yaw_deg);
  }
  const std::string frames = fmt::format("{} ({} frames)", split, errors.size());
  writeRecallPlot(dir / "recall_position.png", "Position recall, " + frames, "limit (m)", 10.0,
                  {{"lateral", lateral}, {"longitudinal", longitudinal}, {"position", position}});
  writeRecallPlot(dir / "recall_yaw.png", "Yaw recall, " + frames, "limit (deg)", 10.0,
                  {{"yaw", yaw}});
  writeFileAtomically(dir / "frame_errors.csv", frameErrorsCsv(errors));
}

// Every start of every search with the first model's estimate from it, both as offsets from the
// truth (East-North metres, degrees), and which one the search chose: how often the truth
// gathers estimates, and how often a look-alike does.
void writeSearchCsv(const std::filesystem::path& path,
                    const std::vector<StartSearchRecord>& searches) {
  std::string csv =
      "frame,start,start_dx_m,start_dy_m,start_dyaw_deg,estimate_dx_m,estimate_dy_m,"
      "estimate_dyaw_deg,estimate_error_m,chosen,agreeing\n";
  const double deg = 180.0 / M_PI;
  for (const StartSearchRecord& s : searches) {
    for (std::size_t k = 0; k < s.starts.size(); ++k) {
      const Pose2& a = s.starts[k];
      const Pose2& e = s.estimates[k];
      csv += fmt::format("{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{},{}\n", s.frame,
                         k, a.x, a.y, a.yaw * deg, e.x, e.y, e.yaw * deg, std::hypot(e.x, e.y),
                         k == s.choice.index ? 1 : 0, k == s.choice.index ? s.choice.agreeing : 0);
    }
  }
  writeFileAtomically(path, csv);
}

// Every verified candidate of every search (offsets from the truth, as start_search.csv), with
// the second stage's estimate and covariance from it and which one went on: what tells the
// truth's basin from a look-alike's.
void writeCandidatesCsv(const std::filesystem::path& path,
                        const std::vector<StartSearchRecord>& searches) {
  std::string csv =
      "frame,candidate,estimate,agreeing,estimate_dx_m,estimate_dy_m,refined_dx_m,refined_dy_m,"
      "refined_dyaw_deg,refined_error_m,cov_xx,cov_xy,cov_yy,cov_xyaw,cov_yyaw,cov_yawyaw,"
      "verified\n";
  const double deg = 180.0 / M_PI;
  for (const StartSearchRecord& s : searches) {
    for (std::size_t k = 0; k < s.candidates.size(); ++k) {
      const SearchCandidate& c = s.candidates[k];
      const Pose2& e = s.estimates[c.choice.index];
      csv += fmt::format("{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}", s.frame, k,
                         c.choice.index, c.choice.agreeing, e.x, e.y, c.refined.x, c.refined.y,
                         c.refined.yaw * deg, std::hypot(c.refined.x, c.refined.y));
      if (c.covariance) {
        const Eigen::Matrix3d& m = *c.covariance;
        csv += fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}", m(0, 0), m(0, 1), m(1, 1),
                           m(0, 2), m(1, 2), m(2, 2));
      } else {
        csv += ",,,,,,";
      }
      csv += fmt::format(",{}\n", k == s.verified ? 1 : 0);
    }
  }
  writeFileAtomically(path, csv);
}

void runEval(const EvalOptions& options) {
  PidlocConfig config = storedPidlocConfig(options.model);
  if (!options.point_sampling.empty()) config.data.point_sampling = options.point_sampling;
  PidlocLocalizer localizer = PidlocLocalizer::load(options.model, config);
  const std::string tiles = options.tiles.empty() ? localizer.config().data.tiles : options.tiles;
  setPidlocThreads(options.threads > 0 ? options.threads : localizer.config().train.threads);
  std::vector<PidlocLocalizer> refiners;
  for (const std::filesystem::path& model : options.refine_with)
    refiners.push_back(PidlocLocalizer::load(model));
  std::vector<const PidlocLocalizer*> stages{&localizer};
  for (const PidlocLocalizer& refiner : refiners) stages.push_back(&refiner);
  CascadeEvaluation cascade = evaluatePidlocCascade(stages, options.data, options.split,
                                                    options.max_frames, tiles, options.search);
  std::vector<FrameError> errors = std::move(cascade.errors);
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
  // Which protocol made the figures travels with them: a ground-truth-centred figure is not
  // comparable to an around-start one.
  nlohmann::ordered_json report = nlohmann::ordered_json::parse(toJson(summarize(errors)));
  report["tiles"] = tiles;
  report["point_sampling"] = localizer.config().data.point_sampling;
  report["split"] = options.split;
  if (!options.refine_with.empty()) {
    // A cascade's figures are not the first model's alone.
    nlohmann::ordered_json refined = nlohmann::ordered_json::array();
    for (const std::filesystem::path& model : options.refine_with)
      refined.push_back(model.filename().string());
    report["refined_by"] = refined;
    report["cascade_stopped_off_map"] = cascade.stopped_off_map;
  }
  if (options.search.enabled()) {
    std::size_t moved = 0;
    for (const StartSearchRecord& r : cascade.searches) moved += r.choice.index != 0 ? 1 : 0;
    report["start_search"] = {{"radii_m", options.search.radii_m},
                              {"ring_starts", options.search.ring_starts},
                              {"agree_m", options.search.agree_m},
                              {"candidates", options.search.candidates},
                              {"distinct_m", options.search.distinct_m},
                              // Frames whose estimate came from another start than the split's.
                              {"frames_moved", moved}};
  }
  const std::string json = report.dump(2) + "\n";
  writeFileAtomically(options.json, json);
  if (!options.plot.empty()) {
    writePlots(options.plot, errors, options.split);
    if (!cascade.searches.empty())
      writeSearchCsv(options.plot / "start_search.csv", cascade.searches);
    if (options.search.candidates > 1)
      writeCandidatesCsv(options.plot / "candidates.csv", cascade.searches);
  }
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
  command->add_option("--plot", options->plot,
                      "folder for recall_position.png, recall_yaw.png and frame_errors.csv");
  command
      ->add_option("--max-frames", options->max_frames, "evaluate only the first N frames (0: all)")
      ->check(wholeNumber());
  CLI::Option* calibrate =
      command->add_option("--calibrate", options->calibrate,
                          "fit the covariance scale on this split (mean NEES = 3) and write the "
                          "calibrated model here; the JSON then reports the calibrated covariance");
  command
      ->add_option("--tiles", options->tiles,
                   "around-start: cut each tile from the drive's GeoTIFF around the perturbed "
                   "start (honest; the default of shipped configs) | ground-truth: the "
                   "layout's truth-centred satmap/ tiles (comparison with published numbers)")
      ->check(CLI::IsMember({"around-start", "ground-truth"}));
  CLI::Option* point_sampling =
      command
          ->add_option("--point-sampling", options->point_sampling,
                       "uniform | range: draw the LiDAR points another way than the model was "
                       "trained with (an ablation; default: the model's data.point_sampling)")
          ->check(CLI::IsMember({"uniform", "range"}))
          // A calibrated model saved from it would carry its stored sampling, not this one.
          ->excludes(calibrate);
  CLI::Option* refine_with =
      command
          ->add_option(
              "--refine-with", options->refine_with,
              "a cascade: this model starts from the estimate before it, with a tile cut "
              "around that estimate (repeatable, in order; e.g. the tracker after the wide "
              "model); the figures are the last stage's against the first start")
          ->check(CLI::ExistingFile)
          // The scale fitted would be the last stage's, under a start distribution of the cascade.
          ->excludes(calibrate)
          // The JSON's point_sampling is one model's; a cascade reads each stage's own.
          ->excludes(point_sampling);
  CLI::Option* search_radius =
      command
          ->add_option("--search-radius", options->search.radii_m,
                       "a search: the first model also starts from --ring-starts poses on a "
                       "circle this many metres around the split's start (repeatable: one circle "
                       "each), and the estimate most others end near goes on")
          ->check(CLI::PositiveNumber)
          // The scale would be fitted to the search's choices, not to the model.
          ->excludes(calibrate);
  command->add_option("--ring-starts", options->search.ring_starts, "starts on each circle")
      ->check(wholeNumber(1))
      ->needs(search_radius)
      ->capture_default_str();
  command
      ->add_option("--agree-m", options->search.agree_m,
                   "metres within which two of the search's estimates agree")
      ->check(CLI::PositiveNumber)
      ->needs(search_radius)
      ->capture_default_str();
  CLI::Option* candidates =
      command
          ->add_option("--candidates", options->search.candidates,
                       "verification: the --refine-with model runs from this many of the "
                       "search's most agreed places; the one scoring highest on votes - 2 log det "
                       "of its position covariance goes on")
          ->check(wholeNumber(1))
          ->needs(search_radius)
          ->needs(refine_with)
          ->capture_default_str();
  command
      ->add_option("--distinct-m", options->search.distinct_m,
                   "metres beyond which two candidate places are distinct")
      ->check(CLI::NonNegativeNumber)
      ->needs(candidates)
      ->capture_default_str();
  command
      ->add_option("--threads", options->threads,
                   "CPU threads (default: the model's train.threads)")
      ->check(wholeNumber(1, 1024));
  command->callback([options] { runEval(*options); });
  return command;
}

}  // namespace pidloc::apps
