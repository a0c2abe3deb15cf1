#pragma once
// The list file of `pidloc traj-eval --batch`: one evaluation a line, "name gt est", separated by
// whitespace; '#' starts a comment line, blank lines are skipped. Relative paths are taken from
// the list file's folder, so that a list travels with the results it names.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc::eval {

struct BatchEntry {
  std::string name;
  std::filesystem::path ground_truth;
  std::filesystem::path estimate;
};

// Throws DataError naming `source` and the line for a line that is not three fields, for a name
// used twice, and for a list without entries.
std::vector<BatchEntry> parseBatchList(std::string_view text, const std::string& source,
                                       const std::filesystem::path& base_folder);
std::vector<BatchEntry> readBatchList(const std::filesystem::path& path);

}  // namespace pidloc::eval
