#include "pidloc/io/key_value_file.h"

#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {

KeyValueFile KeyValueFile::parse(std::string_view text, const std::string& source) {
  KeyValueFile file;
  file.source_ = source;
  for (const TextLine& line : splitLines(text)) {
    if (isBlank(line.text)) continue;
    const std::size_t colon = line.text.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      throw DataError(source, lineName(line.number), "'key: values'",
                      "'" + std::string(trim(line.text).substr(0, 40)) + "'");
    }
    const std::string key(trim(line.text.substr(0, colon)));
    if (file.entries_.count(key)) {
      throw DataError(source, lineName(line.number), "each key once",
                      "'" + key + "' again (first on " + lineName(file.entries_[key].line) + ")");
    }
    file.entries_[key] = {line.number, std::string(trim(line.text.substr(colon + 1)))};
  }
  if (file.entries_.empty()) throw DataError(source, "", "'key: values' lines", "an empty file");
  return file;
}

std::vector<double> KeyValueFile::numbers(const std::string& key, std::size_t count) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) {
    throw DataError(source_, "key '" + key + "'",
                    "the key '" + key + "' with " + std::to_string(count) + " numbers",
                    "no such key");
  }
  return parseDoubles(it->second.value, count, source_,
                      lineName(it->second.line) + ", key '" + key + "'");
}

}  // namespace pidloc
