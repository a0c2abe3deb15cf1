// `pidloc train` and `pidloc eval` as a user runs them, on a cross-view layout on disk. Train
// leaves the final model, the resumable checkpoint, the loss log and its plot. Eval gives the
// metrics JSON, and with --plot the two recall curves and the per-frame errors, which agree with
// the JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/localizer.h"
#include "tests/pidloc/mini_layout.h"
#include "tests/pidloc/tiny.h"
#include "tests/support/run_program.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;

// The rows after a CSV file's header, each split at its commas (empty cells kept).
std::vector<std::vector<std::string>> csvRows(const fs::path& path) {
  std::ifstream file(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(file, line);  // the header
  while (std::getline(file, line)) {
    std::vector<std::string>& cells = rows.emplace_back();
    std::stringstream cells_of(line);
    for (std::string cell; std::getline(cells_of, cell, ',');) cells.push_back(cell);
  }
  return rows;
}

TEST(TrainProgram, WritesTheModelTheLogAndTheLossPlot) {
  testing::MiniLayout layout("train_cli");
  const fs::path config = layout.scratch / "tiny.yaml", out = layout.scratch / "run";
  std::ofstream(config)
      << testing::tinyConfig("PID", "spe", true, "  epochs: 3\n  log_every: 1\n").source_text;
  const testing::ProgramResult r =
      testing::runPidloc("train --config " + config.string() + " --data " + layout.root.string() +
                         " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "model.pt"));
  EXPECT_TRUE(fs::exists(out / "last.pt"));
  std::ifstream log(out / "train_log.csv");
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  EXPECT_EQ(lines, 1 + 3);  // header, then one step per epoch (2 frames, batch 2)
  const cv::Mat plot = cv::imread((out / "loss.png").string());
  ASSERT_FALSE(plot.empty()) << r.output;
  EXPECT_EQ(plot.cols, 1000);
}

TEST(EvalProgram, WritesTheJsonTheRecallPlotsAndTheFrameErrors) {
  testing::MiniLayout layout("eval_cli");
  const fs::path model = layout.scratch / "tiny.pt", json = layout.scratch / "m.json",
                 plots = layout.scratch / "plots";
  PidlocLocalizer(testing::tinyConfig()).save(model);
  const testing::ProgramResult r =
      testing::runPidloc("eval --model " + model.string() + " --data " + layout.root.string() +
                         " --split test2 --json " + json.string() + " --plot " + plots.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream json_file(json);
  const nlohmann::json metrics = nlohmann::json::parse(json_file);
  EXPECT_EQ(metrics["samples"], 1);
  // The protocol travels with the figures: the default cuts tiles around the start, and the
  // refinement block compares the estimate with that start.
  EXPECT_EQ(metrics["tiles"], "around-start");
  EXPECT_EQ(metrics["refinement"]["samples"], 1);
  EXPECT_NEAR(metrics["refinement"]["start_median_m"].get<double>(), std::hypot(10.0, 5.0), 1e-6);
  for (const char* png : {"recall_position.png", "recall_yaw.png"}) {
    const cv::Mat image = cv::imread((plots / png).string());
    ASSERT_FALSE(image.empty()) << png;
    EXPECT_EQ(image.cols, 1000);
  }
  std::ifstream csv(plots / "frame_errors.csv");
  std::string header, line;
  ASSERT_TRUE(std::getline(csv, header) && std::getline(csv, line));
  EXPECT_EQ(header.substr(0, 51), "position_m,lateral_m,longitudinal_m,yaw_deg,latency");
  std::istringstream fields(line);
  double position = 0;
  fields >> position;
  EXPECT_NEAR(position, metrics["position_error_m"]["mean"].get<double>(), 1e-5);
  EXPECT_FALSE(std::getline(csv, line)) << "one frame in test2";

  // --tiles ground-truth reads the layout's truth-centred tiles instead, and says so.
  const fs::path truth_json = layout.scratch / "gt.json";
  ASSERT_EQ(
      testing::runPidloc("eval --model " + model.string() + " --data " + layout.root.string() +
                         " --split test2 --tiles ground-truth --json " + truth_json.string())
          .status,
      0);
  std::ifstream truth_file(truth_json);
  EXPECT_EQ(nlohmann::json::parse(truth_file)["tiles"], "ground-truth");

  // --refine-with makes a cascade and says so; its refinement block keeps the first start.
  const fs::path cascade_json = layout.scratch / "cascade.json";
  ASSERT_EQ(testing::runPidloc("eval --model " + model.string() + " --refine-with " +
                               model.string() + " --data " + layout.root.string() +
                               " --split test2 --json " + cascade_json.string())
                .status,
            0);
  std::ifstream cascade_file(cascade_json);
  const nlohmann::json cascade = nlohmann::json::parse(cascade_file);
  EXPECT_EQ(cascade["refined_by"], nlohmann::json::array({"tiny.pt"}));
  EXPECT_NEAR(cascade["refinement"]["start_median_m"].get<double>(), std::hypot(10.0, 5.0), 1e-6);
  // A cascade is not calibrated (the scale would be the last stage's, under the cascade's starts).
  const testing::ProgramResult both =
      testing::runPidloc("eval --model " + model.string() + " --refine-with " + model.string() +
                         " --calibrate " + (layout.scratch / "c.pt").string() + " --data " +
                         layout.root.string() + " --json " + cascade_json.string());
  EXPECT_NE(both.status, 0);
  EXPECT_NE(both.output.find("excludes"), std::string::npos) << both.output;

  // --starts searches the first model's starts; the JSON says how, --plot lists every start.
  const fs::path search_json = layout.scratch / "search.json";
  const fs::path search_plot = layout.scratch / "search_plot";
  ASSERT_EQ(testing::runPidloc("eval --model " + model.string() + " --search-radius 4" +
                               " --ring-starts 2 --agree-m 1.5 --data " + layout.root.string() +
                               " --split test2 --json " + search_json.string() + " --plot " +
                               search_plot.string())
                .status,
            0);
  std::ifstream search_file(search_json);
  const nlohmann::json search = nlohmann::json::parse(search_file);
  EXPECT_EQ(search["start_search"]["ring_starts"], 2);
  EXPECT_EQ(search["start_search"]["radii_m"], nlohmann::json::array({4.0}));
  EXPECT_DOUBLE_EQ(search["start_search"]["agree_m"].get<double>(), 1.5);
  const std::vector<std::vector<std::string>> rows = csvRows(search_plot / "start_search.csv");
  int chosen = 0;
  for (const std::vector<std::string>& cells : rows) {
    ASSERT_EQ(cells.size(), 11u);
    chosen += cells[9] == "1" ? 1 : 0;  // the `chosen` column
  }
  EXPECT_EQ(rows.size(), 3u) << "one row per start of the one frame";
  EXPECT_EQ(chosen, 1);
  // Starts per circle without a circle are an error, not ignored.
  const testing::ProgramResult starts_alone =
      testing::runPidloc("eval --model " + model.string() + " --ring-starts 4 --data " +
                         layout.root.string() + " --json " + search_json.string());
  EXPECT_NE(starts_alone.status, 0);
  EXPECT_NE(starts_alone.output.find("requires"), std::string::npos) << starts_alone.output;

  // --candidates verifies the search's places with the --refine-with model (none without it);
  // --plot lists every candidate with that model's estimate from it.
  const std::string search_args = "eval --model " + model.string() +
                                  " --search-radius 4 --ring-starts 2 --agree-m 1.5 --data " +
                                  layout.root.string() + " --split test2 --json " +
                                  search_json.string() + " --candidates 2 --distinct-m 0";
  const testing::ProgramResult unverifiable = testing::runPidloc(search_args);
  EXPECT_NE(unverifiable.status, 0);
  EXPECT_NE(unverifiable.output.find("requires"), std::string::npos) << unverifiable.output;
  const fs::path verify_plot = layout.scratch / "verify_plot";
  ASSERT_EQ(testing::runPidloc(search_args + " --refine-with " + model.string() + " --plot " +
                               verify_plot.string())
                .status,
            0);
  std::ifstream verify_file(search_json);
  EXPECT_EQ(nlohmann::json::parse(verify_file)["start_search"]["candidates"], 2);
  const std::vector<std::vector<std::string>> candidates = csvRows(verify_plot / "candidates.csv");
  int verified = 0;
  for (const std::vector<std::string>& cells : candidates) {
    ASSERT_EQ(cells.size(), 17u);
    verified += cells[16] == "1" ? 1 : 0;  // the `verified` column
  }
  EXPECT_EQ(candidates.size(), 2u) << "the two candidates of the one frame";
  EXPECT_EQ(verified, 1);
}

}  // namespace
}  // namespace pidloc
