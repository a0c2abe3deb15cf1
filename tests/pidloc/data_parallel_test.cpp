// Data-parallel `pidloc train`, run as a launcher runs it: real processes, a real
// TCPStore and Gloo on the loopback. Two ranks of batch 2 follow the weights of one process of
// batch 4; ranks that disagree do not start; a rank that dies or hangs ends the run with an error
// that names it, and the checkpoint it leaves resumes on one process.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "pidloc/frontend/pidloc/internal/checkpoint.h"
#include "pidloc/frontend/training/launch_environment.h"
#include "pidloc/io/data_error.h"
#include "tests/pidloc/mini_layout.h"
#include "tests/pidloc/tiny.h"
#include "tests/support/run_program.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A port per test process, so that suites running side by side do not meet in one store. The
// ports stay below Linux's ephemeral range (32768-60999): a port in it can already be bound by
// any outgoing connection on the machine, Gloo's own among them, and the store then fails to
// start.
int testPort(int k) {
  return 20000 + int(getpid() % 4000) * 3 + k;
}

std::string launcherVariables(int rank, int world, int port) {
  return fmt::format("RANK={} WORLD_SIZE={} LOCAL_RANK={} MASTER_ADDR=127.0.0.1 MASTER_PORT={}",
                     rank, world, rank, port);
}

// Starts one rank of `pidloc train` in the background, its output in `log`. The child only
// execs (the test process holds LibTorch's threads); the shell sets the launcher's variables.
pid_t startRank(int rank, int world, int port, const std::string& arguments, const fs::path& log) {
  const std::string command =
      fmt::format("{} exec {}/bin/pidloc train {} > {} 2>&1", launcherVariables(rank, world, port),
                  PIDLOC_BINARY_DIR, arguments, log.string());
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int waitForExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A tiny configuration with `per_rank` frames per step, the given extra train keys, and
// optionally another learning rate.
fs::path writeConfig(const fs::path& path, int per_rank, const std::string& train_keys,
                     const std::string& learning_rate = "0.001") {
  std::string text = testing::tinyConfig("PID", "spe", true, train_keys).source_text;
  const auto replace = [&](const std::string& from, const std::string& to) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  };
  replace("batch_size: 2", "batch_size: " + std::to_string(per_rank));
  replace("learning_rate: 0.001", "learning_rate: " + learning_rate);
  std::ofstream(path) << text;
  return path;
}

bool waitForFile(const fs::path& path, std::chrono::seconds limit) {
  const auto end = Clock::now() + limit;
  while (!fs::exists(path)) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

TEST(LaunchEnvironment, ReadsTorchrunsVariablesAndNamesABadOne) {
  std::map<std::string, std::string> vars;
  const auto lookup = [&](const char* name) -> const char* {
    const auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
  EXPECT_FALSE(parseLaunchEnvironment(lookup).distributed());  // nothing set: one process
  vars = {{"RANK", "2"},
          {"WORLD_SIZE", "4"},
          {"LOCAL_RANK", "0"},
          {"MASTER_ADDR", "n1"},
          {"MASTER_PORT", "29400"}};
  const LaunchEnvironment env = parseLaunchEnvironment(lookup);
  EXPECT_TRUE(env.distributed());
  EXPECT_EQ(env.rank, 2);
  EXPECT_EQ(env.world_size, 4);
  EXPECT_EQ(env.master_addr, "n1");
  EXPECT_EQ(env.master_port, 29400);
  for (const auto& [name, bad] : std::vector<std::pair<std::string, std::string>>{
           {"RANK", "4"}, {"RANK", "x"}, {"MASTER_PORT", "70000"}, {"WORLD_SIZE", "0"}}) {
    auto saved = vars;
    vars[name] = bad;
    try {
      parseLaunchEnvironment(lookup);
      ADD_FAILURE() << name << "=" << bad << " was accepted";
    } catch (const DataError& e) {
      EXPECT_EQ(e.place(), name);
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
    vars = saved;
  }
  vars.erase("MASTER_ADDR");
  EXPECT_THROW(parseLaunchEnvironment(lookup), DataError);
}

// The gradient of the mean loss over 4 samples is the mean of two ranks' gradients over 2 each,
// and the ranks draw the samples (frames, starts, colour jitter) one process would: 20 steps give
// the same weights, up to the rounding of the summation order.
TEST(DataParallelTraining, TwoRanksOfBatchTwoGiveTheWeightsOfOneProcessOfBatchFour) {
  testing::MiniLayout layout("dp_equal", {64, 32}, {}, 4);
  const std::string keys =
      "  epochs: 20\n  log_every: 1\n  checkpoint_every: 1000\n"
      "  colour_jitter: 0.5\n  rank_timeout_s: 60\n";
  const fs::path two = writeConfig(layout.scratch / "two.yaml", 2, keys);
  const fs::path one = writeConfig(layout.scratch / "one.yaml", 4, keys);
  const fs::path out2 = layout.scratch / "ranks", out1 = layout.scratch / "single";

  // Through the launcher script, as a user starts it.
  const testing::ProgramResult ranks = testing::runCommand(fmt::format(
      "cd {} && PIDLOC={}/bin/pidloc MASTER_PORT={} bash scripts/train_distributed.sh 2 {} --data "
      "{} --out {}",
      PIDLOC_SOURCE_DIR, PIDLOC_BINARY_DIR, testPort(0), two.string(), layout.root.string(),
      out2.string()));
  ASSERT_EQ(ranks.status, 0) << ranks.output;
  const testing::ProgramResult single =
      testing::runPidloc("train --config " + one.string() + " --data " + layout.root.string() +
                         " --out " + out1.string());
  ASSERT_EQ(single.status, 0) << single.output;

  const PidlocConfig config = parsePidlocConfig(readAll(two), two.string());
  net::PidlocNet a(config), b(config);
  const CheckpointInfo info =
      net::loadCheckpoint(out2 / "model.pt", config, a, nullptr, torch::kCPU);
  net::loadCheckpoint(out1 / "model.pt", config, b, nullptr, torch::kCPU);
  EXPECT_EQ(info.step, 20);
  EXPECT_EQ(info.samples, 80);
  EXPECT_EQ(info.world_size, 2);
  const auto pa = a->named_parameters(), pb = b->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  double worst = 0.0, moved = 0.0;
  torch::manual_seed(config.train.seed);
  net::PidlocNet initial(config);
  const auto p0 = initial->named_parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const torch::Tensor& wa = pa[i].value();
    const torch::Tensor& wb = pb[i].value();
    const double scale = std::max(wb.abs().max().item<double>(), 1e-6);
    worst = std::max(worst, (wa - wb).abs().max().item<double>() / scale);
    moved = std::max(moved, (wb - p0[i].value()).abs().max().item<double>() / scale);
  }
  std::printf("largest relative weight difference after 20 steps: %.3g\n", worst);
  EXPECT_LT(worst, 1e-5) << "largest relative weight difference";
  EXPECT_GT(moved, 1e-3) << "the weights did not move: the test would pass vacuously";

  // Only rank 0 wrote: one log of 20 steps, whose losses are the single process's.
  const std::string log = readAll(out2 / "train_log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 21);
  EXPECT_TRUE(fs::exists(out2 / "loss.png"));
}

TEST(DataParallelTraining, RanksWithAnotherConfigurationOrSplitDoNotStart) {
  testing::MiniLayout layout("dp_mismatch", {64, 32}, {}, 4);
  // The same layout with one training frame fewer.
  const fs::path other = layout.scratch / "other";
  fs::copy(layout.root, other, fs::copy_options::recursive);
  std::string split = readAll(layout.root / "train_files.txt");
  split.erase(split.rfind('\n', split.size() - 2) + 1);
  std::ofstream(other / "train_files.txt") << split;
  const std::string keys = "  epochs: 2\n  rank_timeout_s: 30\n";
  const fs::path config = writeConfig(layout.scratch / "a.yaml", 2, keys);
  const fs::path faster = writeConfig(layout.scratch / "b.yaml", 2, keys, "0.01");
  struct Case {
    fs::path second_config, second_data;
    std::string what;
  };
  int k = 1;
  for (const Case& c :
       {Case{faster, layout.root, "configuration"}, Case{config, other, "training split"}}) {
    const fs::path log0 = layout.scratch / ("r0_" + std::to_string(k) + ".log"),
                   log1 = layout.scratch / ("r1_" + std::to_string(k) + ".log");
    const std::string out = " --out " + (layout.scratch / ("run" + std::to_string(k))).string();
    const pid_t r0 =
        startRank(0, 2, testPort(k),
                  "--config " + config.string() + " --data " + layout.root.string() + out, log0);
    const pid_t r1 = startRank(
        1, 2, testPort(k),
        "--config " + c.second_config.string() + " --data " + c.second_data.string() + out, log1);
    EXPECT_NE(waitForExit(r0), 0) << readAll(log0);
    EXPECT_NE(waitForExit(r1), 0) << readAll(log1);
    const std::string said = readAll(log0);
    EXPECT_NE(said.find("disagree"), std::string::npos) << said;
    EXPECT_NE(said.find("rank 1's " + c.what), std::string::npos) << said;
    EXPECT_FALSE(fs::exists(layout.scratch / ("run" + std::to_string(k)) / "last.pt"));
    ++k;
  }
}

// A rank that dies (SIGKILL) or stops answering (SIGSTOP) ends the run on the survivor, with an
// error naming it, within train.rank_timeout_s; the last checkpoint is whole and resumes.
TEST(DataParallelTraining, ALostRankEndsTheRunNamedAndTheCheckpointResumes) {
  testing::MiniLayout layout("dp_kill", {64, 32}, {}, 4);
  const double timeout_s = 4.0;
  const fs::path config = writeConfig(
      layout.scratch / "long.yaml", 2,
      fmt::format("  epochs: 100000\n  checkpoint_every: 5\n  rank_timeout_s: {}\n", timeout_s));
  int k = 3;
  for (const int signal : {SIGKILL, SIGSTOP}) {
    const fs::path out = layout.scratch / ("run" + std::to_string(k));
    const fs::path log0 = layout.scratch / ("kill0_" + std::to_string(k) + ".log");
    const std::string args = "--config " + config.string() + " --data " + layout.root.string() +
                             " --out " + out.string();
    const pid_t r0 = startRank(0, 2, testPort(k), args, log0);
    const pid_t r1 = startRank(1, 2, testPort(k), args, layout.scratch / "kill1.log");
    ASSERT_TRUE(waitForFile(out / "last.pt", std::chrono::seconds(60))) << readAll(log0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(r1, signal);
    const auto lost_at = Clock::now();
    const int status = waitForExit(r0);
    const double took = std::chrono::duration<double>(Clock::now() - lost_at).count();
    if (signal == SIGSTOP) kill(r1, SIGKILL);
    waitForExit(r1);
    const std::string said = readAll(log0);
    std::printf("%s: the survivor exited with %d after %.2f s: %s\n",
                signal == SIGKILL ? "SIGKILL" : "SIGSTOP", status, took,
                said.substr(std::min(said.size(), said.rfind("[error]"))).c_str());
    EXPECT_NE(status, 0) << said;
    // Within the timeout plus the survivor's own step, which takes seconds on a loaded 2-core
    // machine (over 9 s beside two trainings); a rank that waited for ever, or for the
    // default rank_timeout_s of 300 s, would still fail this.
    EXPECT_LT(took, timeout_s + 20.0) << said;
    EXPECT_NE(said.find("lost rank 1"), std::string::npos) << said;

    const CheckpointInfo before = readCheckpointInfo(out / "last.pt");
    EXPECT_GT(before.step, 0);
    EXPECT_EQ(before.world_size, 2);
    EXPECT_EQ(before.samples, before.step * 4);
    // One process continues (the world size may change), here for a second of training.
    const fs::path resume = writeConfig(layout.scratch / "resume.yaml", 2,
                                        "  epochs: 100000\n  checkpoint_every: 5\n"
                                        "  max_minutes: 0.02\n");
    const testing::ProgramResult again =
        testing::runPidloc("train --config " + resume.string() + " --data " + layout.root.string() +
                           " --out " + out.string() + " --resume");
    ASSERT_EQ(again.status, 0) << again.output;
    EXPECT_NE(again.output.find("2 rank(s) then, 1 now"), std::string::npos) << again.output;
    const CheckpointInfo after = readCheckpointInfo(out / "last.pt");
    EXPECT_EQ(after.world_size, 1);
    EXPECT_GT(after.samples, before.samples);
    ++k;
  }
}

}  // namespace
}  // namespace pidloc
