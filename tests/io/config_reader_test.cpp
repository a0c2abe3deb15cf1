#include "pidloc/io/config_reader.h"

#include "pidloc/io/text.h"
#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;

const char* kConfig = R"(# a test configuration
odometry:
  voxel_size: 0.5   # metres
  deskew: true
  mode: kiss
window: 20
noise: [1.5, 1.5, 0.02]
)";

TEST(ConfigReader, ReadsTypedValuesAndDefaults) {
  ConfigFile file = ConfigFile::parse(kConfig, "run.yaml");
  ConfigSection root = file.root();
  ConfigSection odometry = root.section("odometry");
  EXPECT_DOUBLE_EQ(odometry.number("voxel_size", 1.0, 0.01, 10.0), 0.5);
  EXPECT_TRUE(odometry.flag("deskew", false));
  EXPECT_EQ(odometry.text("mode", "x", {"kiss", "icp"}), "kiss");
  EXPECT_EQ(odometry.integer("max_points", 7, 1, 100), 7);  // absent: the default
  EXPECT_EQ(root.integer("window", 10, 1, 100), 20);
  EXPECT_EQ(root.numbers("noise", {}, 3, 0.0, 10.0), (std::vector<double>{1.5, 1.5, 0.02}));
  EXPECT_DOUBLE_EQ(root.section("absent").number("x", 3.0, 0.0, 5.0), 3.0);
  EXPECT_NO_THROW(file.finish());
}

TEST(ConfigReader, UnknownKeyNamesFileLineAndKey) {
  ConfigFile file = ConfigFile::parse(kConfig, "run.yaml");
  ConfigSection odometry = file.root().section("odometry");
  odometry.number("voxel_size", 1.0, 0.01, 10.0);
  odometry.flag("deskew", false);
  file.root().integer("window", 10, 1, 100);
  file.root().numbers("noise", {}, 3, 0.0, 10.0);
  expectDataError([&] { file.finish(); }, {"run.yaml", "line 5", "odometry.mode", "unknown key"});
}

TEST(ConfigReader, AKeyGivenTwiceIsAnErrorNamingBothLines) {
  expectDataError(
      [] { ConfigFile::parse("smoother:\n  window_size: 40\n  window_size: 10\n", "run.yaml"); },
      {"run.yaml", "line 3", "smoother.window_size", "each key once", "first on line 2"});
  expectDataError([] { ConfigFile::parse("a: 1\nb: 2\na: 3\n", "x.yaml"); },
                  {"x.yaml", "line 3", "'a' again"});
  // The same key in two sections is two keys.
  ConfigFile file = ConfigFile::parse("p:\n  k: 1\nq:\n  k: 2\n", "ok.yaml");
  EXPECT_EQ(file.root().section("q").integer("k", 0, 0, 9), 2);
}

TEST(ConfigReader, WrongTypeAndOutOfRangeAreErrors) {
  ConfigFile file = ConfigFile::parse(kConfig, "run.yaml");
  ConfigSection odometry = file.root().section("odometry");
  expectDataError([&] { odometry.number("mode", 1.0, 0.0, 1.0); },
                  {"run.yaml", "line 5", "odometry.mode", "a number", "'kiss'"});
  expectDataError([&] { odometry.number("voxel_size", 1.0, 1.0, 2.0); },
                  {"odometry.voxel_size", "[1, 2]", "'0.5'"});
  expectDataError([&] { odometry.integer("voxel_size", 1, 0, 5); }, {"an integer"});
  expectDataError([&] { odometry.flag("mode", false); }, {"true or false"});
  expectDataError([&] { odometry.text("mode", "", {"icp"}); }, {"one of 'icp'"});
  expectDataError([&] { file.root().numbers("noise", {}, 2, 0.0, 10.0); }, {"a list of 2 numbers"});
  expectDataError([&] { file.root().section("window"); }, {"key 'window'", "a mapping"});
}

TEST(ConfigReader, BrokenYamlAndMissingFileAreErrors) {
  expectDataError([] { ConfigFile::parse("a: [1, 2\nb: 3\n", "bad.yaml"); },
                  {"bad.yaml", "valid YAML"});
  expectDataError([] { ConfigFile::parse("- 1\n- 2\n", "list.yaml"); }, {"list.yaml", "mapping"});
  expectDataError([] { ConfigFile::load("/nonexistent/pidloc.yaml"); },
                  {"pidloc.yaml", "cannot open"});
}

TEST(ConfigReader, EveryShippedConfigIsValidYamlMapping) {
  const std::filesystem::path configs = std::filesystem::path(PIDLOC_SOURCE_DIR) / "configs";
  for (const auto& entry : std::filesystem::directory_iterator(configs)) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(ConfigFile::load(entry.path())) << entry.path();
    // Every key says what it is: a comment on its line, or a comment line just above it.
    const std::string text = readTextFile(entry.path());
    bool previous_was_comment = false;
    for (const TextLine& line : splitLines(text)) {
      const std::string_view t = trim(line.text);
      const bool comment_line = !t.empty() && t.front() == '#';
      const bool key_line = !t.empty() && !comment_line && t.find(':') != std::string_view::npos;
      if (key_line) {
        EXPECT_TRUE(t.find('#') != std::string_view::npos || previous_was_comment)
            << entry.path().string() << ":" << line.number << " has no comment: " << t;
      }
      previous_was_comment = comment_line;
    }
  }
}

}  // namespace
}  // namespace pidloc
