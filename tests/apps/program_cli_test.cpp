// The pidloc program as a user meets it: every subcommand has --help, bad arguments give a
// one-line reason and a non-zero exit, and no subcommand is a placeholder.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/run_program.h"

namespace {

using Result = pidloc::testing::ProgramResult;

Result run(const std::string& arguments) {
  return pidloc::testing::runPidloc(arguments);
}

// The subcommands listed by `pidloc --help`.
std::vector<std::string> subcommands() {
  const Result help = run("--help");
  std::vector<std::string> names;
  std::istringstream lines(help.output);
  std::string line;
  bool in_list = false;
  while (std::getline(lines, line)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (!in_list) continue;
    std::istringstream words(line);
    std::string name;
    if (words >> name) names.push_back(name);
  }
  return names;
}

TEST(Program, ListsItsSubcommands) {
  const Result help = run("--help");
  EXPECT_EQ(help.status, 0);
  const std::vector<std::string> names = subcommands();
  for (const char* expected : {"simulate", "odometry", "traj-eval"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end())
        << expected << " missing:\n"
        << help.output;
  }
}

TEST(Program, EverySubcommandHasHelp) {
  for (const std::string& name : subcommands()) {
    const Result help = run(name + " --help");
    EXPECT_EQ(help.status, 0) << name;
    EXPECT_NE(help.output.find("Usage"), std::string::npos) << name << ":\n" << help.output;
    EXPECT_NE(help.output.find("--"), std::string::npos) << name << " documents no option";
  }
}

TEST(Program, BadArgumentsGiveOneLineAndNonZeroExit) {
  for (const std::string& name : subcommands()) {
    const Result bad = run(name + " --no-such-option 3");
    EXPECT_NE(bad.status, 0) << name;
    EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << name << ":\n"
                                                                         << bad.output;
  }
  EXPECT_NE(run("").status, 0);
  const Result unknown = run("teleport");
  EXPECT_NE(unknown.status, 0);
  EXPECT_EQ(std::count(unknown.output.begin(), unknown.output.end(), '\n'), 1) << unknown.output;
}

// A negative or fractional count is refused with the option's name and the range, before any
// work: an unsigned option would take "-3" as 2^64 - 3.
TEST(Program, CountsMustBeWholeNumbersInRange) {
  const std::string drive =
      PIDLOC_SHARED_DATA "/kitti_raw_sample/2011_09_26/2011_09_26_drive_0001_sync";
  const std::pair<std::string, std::string> cases[] = {
      {"simulate --out never_written --start -3", "--start"},
      {"simulate --out never_written --seed -1", "--seed"},
      {"simulate --out never_written --frames 0", "--frames"},
      {"run --sequence " + drive + " --out never_written --max-frames -1", "--max-frames"},
      {"odometry --sequence " + drive + " --out never_written --threads -2", "--threads"},
      {"odometry --sequence " + drive + " --out never_written --threads 1.5", "--threads"},
  };
  for (const auto& [arguments, option] : cases) {
    const Result r = run(arguments);
    EXPECT_NE(r.status, 0) << arguments;
    EXPECT_NE(r.output.find(option + ": a whole number"), std::string::npos) << arguments << ":\n"
                                                                             << r.output;
    EXPECT_LT(r.output.size(), 200u) << r.output;  // one short line, no 300-digit limit
  }
  EXPECT_FALSE(std::filesystem::exists("never_written"));
}

}  // namespace
