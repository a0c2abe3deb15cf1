// The code that docs/factors.md and the header comments print is code that a test compiles.
// Each printed example is a region of a file under tests/factors/docs/ or tests/backend/docs/,
// between `// [doc:NAME]` and `// [/doc:NAME]` (NAME is docs/factors.md:TOPIC for the doc, the
// header's path for a header), and must be the same text once the region's common indentation
// and the marker lines of regions nested in it are taken out. A code block in the doc, or a code
// example in a header comment (a run of `//   ` lines with a statement ending in ';'), that is
// no region fails here, and so does a region that its doc or header no longer prints: an
// example cannot drift from the code that compiles.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = PIDLOC_SOURCE_DIR;
constexpr const char* kDoc = "docs/factors.md";

std::vector<std::string> readLines(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    line.erase(line.find_last_not_of(" \t\r") + 1);
    lines.push_back(line);
  }
  return lines;
}

// The lines without their common indentation, joined.
std::string dedented(const std::vector<std::string>& lines) {
  std::size_t indent = std::string::npos;
  for (const std::string& line : lines)
    if (!line.empty()) indent = std::min(indent, line.find_first_not_of(' '));
  std::string out;
  for (const std::string& line : lines) out += (line.empty() ? line : line.substr(indent)) + '\n';
  return out;
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::string trimmed(const std::string& s) {
  const std::size_t first = s.find_first_not_of(' ');
  return first == std::string::npos ? std::string() : s.substr(first);
}

// NAME of a `// [doc:NAME]` (opening) or `// [/doc:NAME]` (closing) line, else empty.
std::string marker(const std::string& line, bool* closing) {
  const std::string t = trimmed(line);
  for (const bool close : {false, true}) {
    const std::string open = close ? "// [/doc:" : "// [doc:";
    if (startsWith(t, open) && t.back() == ']') {
      *closing = close;
      return t.substr(open.size(), t.size() - open.size() - 1);
    }
  }
  return {};
}

struct Region {
  std::string file;
  std::string text;
};

std::map<std::string, Region> exampleRegions() {
  std::map<std::string, Region> regions;
  for (const char* dir : {"tests/factors/docs", "tests/backend/docs"}) {
    for (const auto& entry : fs::directory_iterator(kSource / dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".h") continue;
      const std::string file = fs::relative(entry.path(), kSource).string();
      std::map<std::string, std::vector<std::string>> open;
      for (const std::string& line : readLines(entry.path())) {
        bool closing = false;
        const std::string name = marker(line, &closing);
        if (name.empty()) {
          for (auto& [n, lines] : open) lines.push_back(line);
        } else if (!closing) {
          EXPECT_EQ(regions.count(name) + open.count(name), 0u) << name << " twice, in " << file;
          open[name];
        } else if (open.count(name) == 0) {
          ADD_FAILURE() << file << " closes " << name << ", which it did not open";
        } else {
          regions[name] = {file, dedented(open[name])};
          open.erase(name);
        }
      }
      for (const auto& [name, lines] : open) ADD_FAILURE() << file << " never closes " << name;
    }
  }
  return regions;
}

std::vector<std::string> fencedBlocks(const std::vector<std::string>& markdown) {
  std::vector<std::string> blocks;
  std::vector<std::string> block;
  bool inside = false;
  for (const std::string& line : markdown) {
    if (startsWith(line, "```")) {
      if (inside) blocks.push_back(dedented(block));
      block.clear();
      inside = !inside;
    } else if (inside) {
      block.push_back(line);
    }
  }
  EXPECT_FALSE(inside) << "a code block of " << kDoc << " is never closed";
  return blocks;
}

// The runs of `//   ` comment lines of a header, without the `//`.
std::vector<std::string> commentRuns(const fs::path& header, std::vector<bool>* is_code) {
  std::vector<std::string> runs;
  std::vector<std::string> run;
  bool code = false;
  const auto finish = [&] {
    if (!run.empty()) {
      runs.push_back(dedented(run));
      is_code->push_back(code);
    }
    run.clear();
    code = false;
  };
  for (const std::string& line : readLines(header)) {
    const std::string t = trimmed(line);
    if (!startsWith(t, "//   ")) {
      finish();
      continue;
    }
    const std::string text = t.substr(2);
    run.push_back(text);
    const std::string statement = trimmed(text.substr(0, text.find("//")));
    code = code || (!statement.empty() && statement.back() == ';');
  }
  finish();
  return runs;
}

// A region's printed place: "docs/factors.md" for "docs/factors.md:ceres", the header for
// "factors/add_factor.h".
std::string placeOf(const std::string& name) {
  return name.substr(0, name.find(':'));
}

TEST(DocsExamples, EveryCodeBlockOfTheDocIsACompiledExample) {
  const std::map<std::string, Region> regions = exampleRegions();
  const std::vector<std::string> blocks = fencedBlocks(readLines(kSource / kDoc));
  EXPECT_GE(blocks.size(), 4u);  // Ceres, g2o, GTSAM, the sliding window
  for (const std::string& block : blocks) {
    const bool compiled = std::any_of(regions.begin(), regions.end(), [&](const auto& r) {
      return placeOf(r.first) == kDoc && r.second.text == block;
    });
    EXPECT_TRUE(compiled) << kDoc << " prints a block that no example region under tests/*/docs/ "
                          << "holds (edit the example and copy it, or add one):\n"
                          << block;
  }
  for (const auto& [name, region] : regions) {
    if (placeOf(name) != kDoc) continue;
    EXPECT_NE(std::find(blocks.begin(), blocks.end(), region.text), blocks.end())
        << kDoc << " no longer prints " << name << " of " << region.file << ":\n"
        << region.text;
  }
}

TEST(DocsExamples, EveryCodeExampleInAHeaderCommentIsACompiledExample) {
  const std::map<std::string, Region> regions = exampleRegions();
  int examples = 0;
  for (const char* dir : {"factors", "backend", "gtsam"}) {
    for (const auto& entry : fs::directory_iterator(kSource / dir)) {
      if (entry.path().extension() != ".h") continue;
      const std::string header = std::string(dir) + "/" + entry.path().filename().string();
      std::vector<bool> is_code;
      const std::vector<std::string> runs = commentRuns(entry.path(), &is_code);
      for (std::size_t i = 0; i < runs.size(); ++i) {
        if (!is_code[i]) continue;
        ++examples;
        const bool compiled = std::any_of(regions.begin(), regions.end(), [&](const auto& r) {
          return placeOf(r.first) == header && r.second.text == runs[i];
        });
        EXPECT_TRUE(compiled) << header << " prints code that no example region named " << header
                              << " holds:\n"
                              << runs[i];
      }
      for (const auto& [name, region] : regions) {
        if (placeOf(name) != header) continue;
        EXPECT_NE(std::find(runs.begin(), runs.end(), region.text), runs.end())
            << header << " no longer prints " << name << " of " << region.file << ":\n"
            << region.text;
      }
    }
  }
  // add_factor.h, unary_pose_factor.h, sliding_window_smoother.h, gtsam/absolute_pose_factor.h
  EXPECT_GE(examples, 4);
}

// The checks above find what they should: a region read back from its file, a fenced block,
// and a code run of a header comment beside a formula that is no code.
TEST(DocsExamples, TheExtractorsFindRegionsBlocksAndCodeRuns) {
  const std::map<std::string, Region> regions = exampleRegions();
  ASSERT_EQ(regions.count("factors/add_factor.h"), 1u);
  EXPECT_TRUE(startsWith(regions.at("factors/add_factor.h").text, "ceres::Problem problem;\n"));
  ASSERT_EQ(regions.count("docs/factors.md:gtsam"), 1u);
  // The nested region's markers are not part of the outer one; its code is.
  const std::string& gtsam = regions.at("docs/factors.md:gtsam").text;
  EXPECT_EQ(gtsam.find("[doc:"), std::string::npos);
  EXPECT_NE(gtsam.find("\n  graph.emplace_shared"), std::string::npos);

  const fs::path scratch =
      fs::temp_directory_path() / ("pidloc_docs_test_" + std::to_string(::getpid()) + ".h");
  {
    std::ofstream out(scratch);
    out << "// Prose.\n//   H = J^T J,  b = J^T r\n//\n//   Foo foo;\n//   foo.bar(1,\n"
           "//           2);  // why\n";
  }
  std::vector<bool> is_code;
  const std::vector<std::string> runs = commentRuns(scratch, &is_code);
  fs::remove(scratch);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_FALSE(is_code[0]);
  EXPECT_TRUE(is_code[1]);
  EXPECT_EQ(runs[1], "Foo foo;\nfoo.bar(1,\n        2);  // why\n");
  EXPECT_EQ(fencedBlocks({"text", "```cpp", "  a;", "  b;", "```", "```", "c", "```"}),
            (std::vector<std::string>{"a;\nb;\n", "c\n"}));
}

}  // namespace
