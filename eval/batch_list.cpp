#include "pidloc/eval/batch_list.h"

#include <set>

#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc::eval {

std::vector<BatchEntry> parseBatchList(std::string_view text, const std::string& source,
                                       const std::filesystem::path& base_folder) {
  std::vector<BatchEntry> entries;
  std::set<std::string> names;
  for (const TextLine& line : splitLines(text)) {
    const std::string_view content = trim(line.text);
    if (content.empty() || content.front() == '#') continue;
    const std::vector<std::string_view> fields = splitWhitespace(content);
    if (fields.size() != 3) {
      throw DataError(source, lineName(line.number), "3 fields: name gt est",
                      std::to_string(fields.size()));
    }
    BatchEntry entry;
    entry.name = std::string(fields[0]);
    if (!names.insert(entry.name).second) {
      throw DataError(source, lineName(line.number), "a name not used before", entry.name);
    }
    entry.ground_truth = base_folder / std::filesystem::path(std::string(fields[1]));
    entry.estimate = base_folder / std::filesystem::path(std::string(fields[2]));
    entries.push_back(std::move(entry));
  }
  if (entries.empty()) throw DataError(source, "", "at least one line \"name gt est\"", "none");
  return entries;
}

std::vector<BatchEntry> readBatchList(const std::filesystem::path& path) {
  return parseBatchList(readTextFile(path), path.string(), path.parent_path());
}

}  // namespace pidloc::eval
