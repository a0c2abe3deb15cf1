// Outputs written whole or not at all: one file, a folder, and a set of files that belong
// together.
#include "pidloc/io/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "pidloc/io/data_error.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

std::string contents(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t entries(const fs::path& folder) {
  return std::size_t(std::distance(fs::directory_iterator(folder), fs::directory_iterator{}));
}

TEST(WriteFilesAtomically, WritesEveryFileOnceAllAreWritten) {
  const ScratchDir dir;
  writeFilesAtomically({PendingFile::text(dir / "a.json", "{}\n"),
                        PendingFile::text(dir / "tables" / "b.md", "| x |\n")});
  EXPECT_EQ(contents(dir / "a.json"), "{}\n");
  EXPECT_EQ(contents(dir / "tables" / "b.md"), "| x |\n");
  EXPECT_EQ(entries(dir.path()), 2u);  // a.json and tables/, no temporary beside them
}

TEST(WriteFilesAtomically, WritesNoneWhenOneFailsAndNamesIt) {
  const ScratchDir dir;
  std::ofstream(dir / "a_file") << "not a folder\n";
  try {
    writeFilesAtomically({PendingFile::text(dir / "a.json", "{}\n"),
                          PendingFile::text(dir / "a_file" / "b.md", "| x |\n")});
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("a_file"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "a.json"));
  EXPECT_EQ(entries(dir.path()), 1u);  // only a_file: the first file's temporary is gone

  // A writer that throws is named as well, and nothing is left.
  const PendingFile broken{dir / "c.png",
                           [](const fs::path&) { throw std::runtime_error("encoder failed"); }};
  try {
    writeFilesAtomically({PendingFile::text(dir / "a.json", "{}\n"), broken});
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("c.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("encoder failed"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "a.json"));
  EXPECT_EQ(entries(dir.path()), 1u);
}

// Where the output cannot go is found before the work: a parent that is a file, a folder with
// content. An empty folder is accepted and left as it was.
TEST(RequireNewOrEmptyFolder, ChecksTheOutputCanBeWrittenBeforeTheWork) {
  const ScratchDir dir;
  std::ofstream(dir / "a_file") << "not a folder\n";
  try {
    requireNewOrEmptyFolder(dir / "a_file" / "out");
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("a folder the output can be written in"),
              std::string::npos)
        << e.what();
  }
  fs::create_directories(dir / "full");
  std::ofstream(dir / "full" / "x") << "x\n";
  EXPECT_THROW(requireNewOrEmptyFolder(dir / "full"), DataError);
  fs::create_directories(dir / "empty");
  requireNewOrEmptyFolder(dir / "empty");
  requireNewOrEmptyFolder(dir / "new" / "out");  // its parent is made, the folder is not
  EXPECT_TRUE(fs::is_directory(dir / "empty"));
  EXPECT_FALSE(fs::exists(dir / "new" / "out"));
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {  // no probe left
    EXPECT_EQ(e.path().string().find(".probe"), std::string::npos) << e.path();
  }
}

// A run killed before it could clean up leaves <out>.partial<pid>: the next check removes it,
// and never the staging folder of a process that is still running (this one).
TEST(RequireNewOrEmptyFolder, RemovesTheStagingFoldersOfProcessesThatAreGone) {
  const ScratchDir dir;
  const fs::path out = dir / "run";
  const fs::path gone = dir / "run.partial4194302";
  const fs::path alive = dir / ("run.partial" + std::to_string(::getpid()));
  const fs::path other = dir / "runs.partial4194302";  // another output's
  for (const fs::path& p : {gone, alive, other}) {
    fs::create_directories(p);
    std::ofstream(p / "plot.png") << "truncated";
  }
  requireNewOrEmptyFolder(out);
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_TRUE(fs::exists(alive / "plot.png"));
  EXPECT_TRUE(fs::exists(other / "plot.png"));
}

}  // namespace
}  // namespace pidloc
