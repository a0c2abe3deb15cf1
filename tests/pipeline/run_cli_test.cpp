// `pidloc run` as a user runs it: the output folder with every file the README promises, the
// metrics.json keys of shared/DESIGN.md, and one-line errors that name the bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pidloc/backend/g2o_reader.h"
#include "pidloc/io/text.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/pipeline/run_report.h"
#include "tests/pipeline/pipeline_test_support.h"
#include "tests/support/run_program.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::pipelineData;
using testing::ScratchDir;

using Result = testing::ProgramResult;
using testing::runPidloc;

// The named columns of a CSV with a header line, one row per line after it.
std::vector<std::vector<std::string>> csvColumns(const fs::path& path,
                                                 const std::vector<std::string>& names) {
  std::istringstream in(readTextFile(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  std::vector<std::size_t> at;
  for (const std::string& n : names) {
    const auto it = std::find(header.begin(), header.end(), n);
    EXPECT_NE(it, header.end()) << path << " has no column " << n;
    at.push_back(it == header.end() ? 0 : std::size_t(it - header.begin()));
  }
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream c(line);
    for (std::string cell; std::getline(c, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    std::vector<std::string> row;
    for (std::size_t i : at) row.push_back(i < cells.size() ? cells[i] : "");
    rows.push_back(row);
  }
  return rows;
}

TEST(RunCommand, WritesTrajectoriesMetricsAndPlots) {
  ScratchDir dir;
  const fs::path out = dir / "run";
  const Result r =
      runPidloc("run --quiet --sequence " + pipelineData().drive.string() + " --model " +
                pipelineData().model.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  // The summary names the folder where the results are, not the staging folder they were in.
  EXPECT_NE(r.output.find("results in " + fs::absolute(out).lexically_normal().string() + " ("),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find(".partial"), std::string::npos) << r.output;
  for (const char* name : {"fused.txt", "fused.tum", "online.txt", "online.tum", "odometry.txt",
                           "odometry.tum", "ground_truth.txt", "ground_truth.tum", "fixes.csv",
                           "gravity.csv", "searches.csv", "online.csv", "metrics.json", "graph.g2o",
                           "plots/trajectory_map.png", "plots/ape_over_distance.png"}) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name;
  }
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
  EXPECT_EQ(readTrajectory(out / "fused.txt").size(), 40u);
  EXPECT_EQ(readTrajectory(out / "odometry.tum").size(), 40u);

  const nlohmann::json m = nlohmann::json::parse(readTextFile(out / "metrics.json"));
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_EQ(m["last_frame"], 39);
  // The process's memory as the run went: the first frame's (and every 500th), and the peak.
  ASSERT_EQ(m["memory"]["resident_mb"].size(), 1u) << m["memory"].dump();
  EXPECT_EQ(m["memory"]["resident_mb"][0]["frame"], 0);
  EXPECT_GT(m["memory"]["resident_mb"][0]["mb"].get<double>(), 10.0);
  EXPECT_GE(m["memory"]["peak_resident_mb"].get<double>(),
            m["memory"]["resident_mb"][0]["mb"].get<double>());
  const Trajectory truth_poses = readTrajectory(out / "ground_truth.txt");
  for (const char* run : {"fused", "online", "odometry"}) {
    ASSERT_TRUE(m.contains(run)) << m.dump(2);
    EXPECT_EQ(m[run]["poses"], 40);
    EXPECT_EQ(m[run]["alignment"], "none");
    EXPECT_TRUE(m[run].contains("rpe_trans_m"));
    EXPECT_TRUE(m[run].contains("kitti_t_err_pct"));
    // The figures are those of the trajectory file beside them, against the truth, unaligned.
    const Trajectory estimate = readTrajectory(out / (std::string(run) + ".txt"));
    double horizontal = 0.0, full = 0.0;
    for (std::size_t i = 0; i < estimate.size(); ++i) {
      const Eigen::Vector3d d =
          estimate.poses[i].translation() - truth_poses.poses[i].translation();
      horizontal += d.head<2>().squaredNorm();
      full += d.squaredNorm();
    }
    EXPECT_NEAR(m[run]["ape_horizontal_m"]["rmse"].get<double>(), std::sqrt(horizontal / 40), 1e-3)
        << run;
    EXPECT_NEAR(m[run]["ape_trans_m"]["rmse"].get<double>(), std::sqrt(full / 40), 1e-3) << run;
  }
  // The fixes' error correlation is that of the measured fixes' errors in fixes.csv.
  const std::vector<std::vector<std::string>> fixes =
      csvColumns(out / "fixes.csv", {"measured_x", "measured_y", "true_x", "true_y"});
  std::vector<Eigen::Vector2d> fix_errors;
  for (const std::vector<std::string>& f : fixes) {
    if (f[0].empty()) continue;  // a fix that was not measured
    fix_errors.emplace_back(std::stod(f[0]) - std::stod(f[2]), std::stod(f[1]) - std::stod(f[3]));
  }
  EXPECT_EQ(m["fix_error_correlation"]["fixes"].get<std::size_t>(), fix_errors.size());
  EXPECT_NEAR(m["fix_error_correlation"]["integrated_time"].get<double>(),
              errorCorrelation(fix_errors, 20).integrated_time, 0.05);
  // The default start (sigma 2 m / 2 deg) is inside the tracker's capture range: lock is never
  // lost, and there is no search.
  EXPECT_TRUE(m["relocalization"]["enabled"].get<bool>());
  EXPECT_EQ(m["relocalization"]["losses"].size(), 0u) << m["relocalization"].dump();
  EXPECT_EQ(m["relocalization"]["searches"], 0);
  EXPECT_EQ(m["online_consistency"]["frames"], 40);
  // The mean NEES is that of online.csv's frames.
  double nees_sum = 0.0;
  const std::vector<std::vector<std::string>> online = csvColumns(out / "online.csv", {"nees"});
  for (const std::vector<std::string>& f : online) nees_sum += std::stod(f[0]);
  ASSERT_EQ(online.size(), 40u);
  EXPECT_NEAR(m["online_consistency"]["nees_mean"].get<double>(), nees_sum / 40.0,
              1e-3 * nees_sum / 40.0 + 1e-4);
  // The drive's graph in g2o's standard types: one chain of keyframes, every accepted fix.
  const PoseGraph graph = readG2o((out / "graph.g2o").string());
  EXPECT_EQ(graph.relatives.size() + 1, graph.poses.size());
  EXPECT_EQ(int(graph.absolutes.size()), m["fixes"]["accepted"].get<int>());
  EXPECT_EQ(graph.priors.size(), 1u);
  // Every measured fix is in the refinement figures.
  EXPECT_EQ(m["fix_refinement"]["samples"].get<int>(),
            m["fixes"]["attempted"].get<int>() - m["fixes"]["skipped"].get<int>());
  EXPECT_TRUE(m["gaps"].is_array());
  EXPECT_EQ(m["gaps"].size(), 0u);
  EXPECT_GE(m["fixes"]["attempted"].get<int>(), 1);
  EXPECT_NEAR(m["timings"]["frames_per_second"].get<double>(),
              40.0 / m["timings"]["wall_s"].get<double>(),
              1e-6 * m["timings"]["frames_per_second"].get<double>());
  // The 40 frames hold one 4 s accelerometer window: one line in gravity.csv.
  const std::string gravity_csv = readTextFile(out / "gravity.csv");
  EXPECT_EQ(gravity_csv.substr(0, 6), "frame,");
  EXPECT_EQ(m["gravity"]["readings"].get<long>(),
            std::count(gravity_csv.begin(), gravity_csv.end(), '\n') - 1)
      << m["gravity"].dump();
  EXPECT_TRUE(m["gravity"].contains("tilt_error_deg"));
  // The fixture has a DEM beside its map: the run found it and used it every 10 m.
  EXPECT_EQ(m["dem"], fs::absolute(pipelineData().dem).lexically_normal().string());
  EXPECT_GE(m["height"]["accepted"].get<int>(), 2) << m["height"].dump();
  // Every frame ran the odometry, every fix attempt PIDLoc.
  EXPECT_EQ(m["timings"]["odometry_ms"]["count"], 40);
  EXPECT_EQ(m["timings"]["pidloc_ms"]["count"], m["fixes"]["attempted"]);
  EXPECT_LE(m["timings"]["odometry_ms"]["median"].get<double>(),
            m["timings"]["odometry_ms"]["max"].get<double>());
  // The odometry starts from the configured initial fix error (configs/run.yaml defaults).
  const Trajectory odometry = readTrajectory(out / "odometry.txt");
  const Trajectory truth = readTrajectory(out / "ground_truth.txt");
  EXPECT_NEAR(odometry.poses[0].translation().x() - truth.poses[0].translation().x(), 1.5, 1e-6);
  EXPECT_NEAR(odometry.poses[0].translation().y() - truth.poses[0].translation().y(), -1.0, 1e-6);
}

TEST(RunCommand, BadInputGivesOneLineNamingIt) {
  ScratchDir dir;
  const std::string drive = " --sequence " + pipelineData().drive.string();
  const std::string model = " --model " + pipelineData().model.string();
  // An output folder with something in it is never overwritten.
  fs::create_directories(dir / "full");
  std::ofstream(dir / "full" / "keep.txt") << "mine\n";
  Result r = runPidloc("run --quiet" + drive + model + " --out " + (dir / "full").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("empty output folder"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "full" / "keep.txt"));
  // A map that does not exist.
  r = runPidloc("run --quiet" + drive + model + " --map " + (dir / "none.tif").string() +
                " --out " + (dir / "a").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("none.tif"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a"));
  // A model without a covariance head.
  PidlocLocalizer(loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml"))
      .save(dir / "plain.pt");
  r = runPidloc("run --quiet" + drive + " --model " + (dir / "plain.pt").string() + " --out " +
                (dir / "b").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("covariance head"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b"));
  // An orthophoto given as the terrain model.
  r = runPidloc("run --quiet" + drive + model + " --dem " + pipelineData().map.string() +
                " --out " + (dir / "c").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("1 band"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(pipelineData().map.filename().string()), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "c"));
}

// A truncated satellite GeoTIFF opens, and its unreadable blocks cost the fixes over them and the
// picture over the map, said plainly, but never the trajectories and metrics of the run.
TEST(RunCommand, AMapThatCannotBeReadCostsThePicturesNotTheRun) {
  ScratchDir dir;
  const fs::path map = dir / "truncated.tif";
  fs::copy_file(pipelineData().map, map);
  fs::resize_file(map, fs::file_size(map) / 2);
  const fs::path out = dir / "run";
  const Result r = runPidloc("run --quiet --sequence " + pipelineData().drive.string() +
                             " --model " + pipelineData().model.string() + " --map " +
                             map.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("plots not written"), std::string::npos) << r.output;
  EXPECT_EQ(readTrajectory(out / "fused.txt").size(), 40u);
  const nlohmann::json m = nlohmann::json::parse(readTextFile(out / "metrics.json"));
  EXPECT_EQ(m["fused"]["poses"], 40);
  EXPECT_GE(m["fixes"]["skipped"].get<int>(), 1) << m["fixes"].dump();
}

// A configuration with a fix every frame (a slow run, to stop midway) in `dir`, and the command
// that runs the fixture drive with it into `out`.
std::string slowRunCommand(const ScratchDir& dir, const fs::path& out) {
  const fs::path config = dir / "every_frame.yaml";
  std::ofstream(config) << "localization:\n  interval_m: 0.0  # a fix every frame: a slow run\n";
  return fs::path(PIDLOC_BINARY_DIR "/bin/pidloc").string() + " run --sequence " +
         pipelineData().drive.string() + " --model " + pipelineData().model.string() +
         " --config " + config.string() + " --out " + out.string();
}

// Ctrl-C stops the run at the end of its frame and keeps what was done: every output for the
// frames done, metrics.json saying so, a non-zero exit and no staging folder left.
TEST(RunCommand, AnInterruptedRunWritesTheFramesDone) {
  ScratchDir dir;
  const fs::path out = dir / "run", err = dir / "err.txt";
  const std::string run = slowRunCommand(dir, out);
  // SIGINT as soon as the progress bar shows (the handler is in place before it).
  const Result r = testing::runCommand(
      "bash -c '" + run + " 2>" + err.string() + " & pid=$!; for i in $(seq 400); do grep -q " +
      "frames " + err.string() + " && break; sleep 0.01; done; kill -INT $pid; wait $pid; " +
      "echo exit=$?'");
  ASSERT_NE(r.output.find("exit="), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("exit=0"), std::string::npos) << r.output;
  const std::string stderr_text = readTextFile(err);
  EXPECT_NE(stderr_text.find("stopped by signal 2"), std::string::npos) << stderr_text;
  const nlohmann::json m = nlohmann::json::parse(readTextFile(out / "metrics.json"));
  EXPECT_FALSE(m["complete"].get<bool>());
  const std::size_t frames = m["frames"].get<std::size_t>();
  EXPECT_LT(frames, 40u);
  EXPECT_GE(frames, 1u);
  EXPECT_EQ(m["last_frame"].get<std::size_t>(), frames - 1);
  EXPECT_EQ(readTrajectory(out / "fused.txt").size(), frames);
  EXPECT_EQ(readTrajectory(out / "ground_truth.txt").size(), frames);
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
}

// A run that dies without unwinding (SIGKILL here, a crash alike) keeps the causal trajectory
// of the frames it did: online.tum and odometry.tum are streamed into its staging folder, which
// the next run into the same folder removes.
TEST(RunCommand, AKilledRunKeepsTheFramesItDidInItsStagingFolder) {
  ScratchDir dir;
  const fs::path out = dir / "run", err = dir / "err.txt";
  const std::string run = slowRunCommand(dir, out);
  // SIGKILL once the streamed online trajectory holds five frames.
  const Result r = testing::runCommand(
      "bash -c '" + run + " 2>" + err.string() + " & pid=$!; for i in $(seq 1000); do n=$(cat " +
      out.string() + ".partial$pid/online.tum 2>/dev/null | wc -l); [ \"$n\" -ge 5 ] && break; " +
      "sleep 0.005; done; kill -KILL $pid; wait $pid; echo exit=$? pid=$pid'");
  ASSERT_NE(r.output.find("exit=137"), std::string::npos) << r.output;
  const std::string pid = r.output.substr(r.output.find("pid=") + 4);
  const fs::path staging = out.string() + ".partial" + std::string(pid.begin(), pid.end() - 1);
  ASSERT_TRUE(fs::exists(staging)) << staging;
  EXPECT_FALSE(fs::exists(out));
  const Trajectory online = readTrajectory(staging / "online.tum", TrajectoryFormat::kTum);
  EXPECT_GE(online.size(), 5u);
  EXPECT_LT(online.size(), 40u);
  EXPECT_EQ(readTrajectory(staging / "odometry.tum", TrajectoryFormat::kTum).size(), online.size());
  // The next run into the folder cleans it up and writes the whole run, the same poses first.
  const Result again = testing::runCommand(run + " --quiet");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_FALSE(fs::exists(staging));
  const Trajectory whole = readTrajectory(out / "online.tum", TrajectoryFormat::kTum);
  ASSERT_EQ(whole.size(), 40u);
  for (std::size_t i = 0; i < online.size(); ++i) {
    EXPECT_TRUE(whole.poses[i].isApprox(online.poses[i], 1e-9)) << i;
  }
}

// Determinism by default: the odometry's sums are split and joined in one fixed pattern for any
// number of threads, Ceres solves on one, and so does LibTorch unless localization.threads asks
// for more. Two runs of one drive write the same bytes.
TEST(RunCommand, TwoRunsOfOneDriveWriteTheSameBytes) {
  ScratchDir dir;
  const std::string common = "run --quiet --sequence " + pipelineData().drive.string() +
                             " --model " + pipelineData().model.string() + " --out ";
  for (const char* name : {"a", "b"}) {
    const Result r = runPidloc(common + (dir / name).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  for (const char* file : {"fused.txt", "online.txt", "odometry.txt", "fixes.csv", "graph.g2o"}) {
    EXPECT_EQ(readTextFile(dir / "a" / file), readTextFile(dir / "b" / file)) << file;
  }
}

// An output folder that cannot be written is found before the first frame.
TEST(RunCommand, AnOutputThatCannotBeWrittenIsRefusedBeforeTheWork) {
  ScratchDir dir;
  std::ofstream(dir / "a_file") << "not a folder\n";
  const Result r =
      runPidloc("run --quiet --sequence " + pipelineData().drive.string() + " --model " +
                pipelineData().model.string() + " --out " + (dir / "a_file" / "run").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("a folder the output can be written in"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("run: 40 frames"), std::string::npos) << r.output;  // no frame ran
}

}  // namespace
}  // namespace pidloc
