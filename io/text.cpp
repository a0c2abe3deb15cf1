#include "pidloc/io/text.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>

#include "pidloc/io/data_error.h"

namespace pidloc {
namespace {
std::string quoteToken(std::string_view token) {
  constexpr std::size_t kMaxShown = 40;
  std::string shown(token.substr(0, kMaxShown));
  if (token.size() > kMaxShown) shown += "...";
  return "'" + shown + "'";
}

template <typename Buffer>
Buffer readFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw DataError(path.string(), "", "a file", "a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(path.string(), "", "a readable file", "none (cannot open)");
  Buffer data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw DataError(path.string(), "", "a readable file", "a read error");
  return data;
}
}  // namespace

std::string readTextFile(const std::filesystem::path& path) {
  return readFile<std::string>(path);
}
std::vector<char> readBinaryFile(const std::filesystem::path& path) {
  return readFile<std::vector<char>>(path);
}

std::vector<TextLine> splitLines(std::string_view text) {
  std::vector<TextLine> lines;
  std::size_t start = 0, number = 1;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({number++, line});
    start = end + 1;
  }
  return lines;
}

bool isBlank(std::string_view line) {
  return trim(line).empty();
}

std::string_view trim(std::string_view text) {
  const char* ws = " \t\r\n\f\v";
  const std::size_t begin = text.find_first_not_of(ws);
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(ws);
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string_view> splitWhitespace(std::string_view text) {
  std::vector<std::string_view> tokens;
  const char* ws = " \t\r\n\f\v";
  std::size_t pos = text.find_first_not_of(ws);
  while (pos != std::string_view::npos) {
    std::size_t end = text.find_first_of(ws, pos);
    if (end == std::string_view::npos) end = text.size();
    tokens.push_back(text.substr(pos, end - pos));
    pos = text.find_first_not_of(ws, end);
  }
  return tokens;
}

double parseDouble(std::string_view token, const std::string& source, const std::string& place) {
  std::string_view digits = token;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // from_chars rejects '+'
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty()) {
    throw DataError(source, place, "a number", quoteToken(token));
  }
  if (!std::isfinite(value)) throw DataError(source, place, "a finite number", quoteToken(token));
  return value;
}

long long parseInteger(std::string_view token, const std::string& source,
                       const std::string& place) {
  long long value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size() || token.empty()) {
    throw DataError(source, place, "an integer", quoteToken(token));
  }
  return value;
}

std::vector<double> parseDoubles(std::string_view text, const std::string& source,
                                 const std::string& place) {
  std::vector<double> values;
  for (std::string_view token : splitWhitespace(text)) {
    values.push_back(parseDouble(token, source, place));
  }
  return values;
}

std::vector<double> parseDoubles(std::string_view text, std::size_t count,
                                 const std::string& source, const std::string& place) {
  const std::vector<std::string_view> tokens = splitWhitespace(text);
  if (tokens.size() != count) {
    throw DataError(source, place, std::to_string(count) + " numbers",
                    std::to_string(tokens.size()));
  }
  std::vector<double> values;
  values.reserve(count);
  for (std::string_view token : tokens) values.push_back(parseDouble(token, source, place));
  return values;
}

std::string lineName(std::size_t number) {
  return "line " + std::to_string(number);
}

}  // namespace pidloc
