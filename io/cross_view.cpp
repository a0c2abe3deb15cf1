#include "pidloc/io/cross_view.h"

#include <fmt/format.h>

#include "pidloc/io/atomic_file.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {

std::vector<SplitEntry> parseSplitFile(std::string_view text, const std::string& source) {
  std::vector<SplitEntry> entries;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    const std::string place = lineName(line.number);
    const std::vector<std::string_view> tokens = splitWhitespace(line.text);
    if (tokens.size() != 1 && tokens.size() != 4) {
      throw DataError(source, place, "'date/drive/frame.png' optionally followed by 3 numbers",
                      fmt::format("{} fields", tokens.size()));
    }
    const std::string name(tokens[0]);
    const std::size_t a = name.find('/');
    const std::size_t b = a == std::string::npos ? a : name.find('/', a + 1);
    if (b == std::string::npos || name.size() < 5 || name.substr(name.size() - 4) != ".png" ||
        name.find('/', b + 1) != std::string::npos || a == 0 || b == a + 1 ||
        b + 5 >= name.size() + 1) {
      throw DataError(source, place, "a name 'date/drive/frame.png'",
                      "'" + name.substr(0, 60) + "'");
    }
    SplitEntry e;
    e.date = name.substr(0, a);
    e.drive = name.substr(a + 1, b - a - 1);
    e.frame = name.substr(b + 1, name.size() - 4 - b - 1);
    if (e.frame.empty()) throw DataError(source, place, "a frame name before '.png'", "none");
    if (tokens.size() == 4) {
      double v[3];
      for (int k = 0; k < 3; ++k) {
        v[k] = parseDouble(tokens[k + 1], source, place);
        if (v[k] < -1.0 || v[k] > 1.0) {
          throw DataError(source, place, "shifts in [-1, 1]", fmt::format("{}", v[k]));
        }
      }
      e.shift_x = v[0];
      e.shift_y = v[1];
      e.theta = v[2];
    }
    entries.push_back(std::move(e));
  }
  if (entries.empty()) throw DataError(source, "", "at least one entry", "an empty split file");
  return entries;
}

std::vector<SplitEntry> readSplitFile(const std::filesystem::path& path) {
  return parseSplitFile(readTextFile(path), path.string());
}

void writeSplitFile(const std::filesystem::path& path, const std::vector<SplitEntry>& entries) {
  std::string out;
  for (const SplitEntry& e : entries) {
    out += e.name();
    if (e.shift_x && e.shift_y && e.theta) {
      out += fmt::format(" {:.6f} {:.6f} {:.6f}", *e.shift_x, *e.shift_y, *e.theta);
    }
    out += "\n";
  }
  writeFileAtomically(path, out);
}

}  // namespace pidloc
