#pragma once
// Strict text parsing shared by every reader. Numbers go through std::from_chars: no locale,
// no silent zero for a bad token (unlike atof/stringstream), every failure a DataError.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc {

// The whole file, or a DataError naming it when it cannot be opened or read.
std::string readTextFile(const std::filesystem::path& path);
std::vector<char> readBinaryFile(const std::filesystem::path& path);

// One line of a text, numbered from 1, without its line terminator (\n or \r\n).
struct TextLine {
  std::size_t number = 0;
  std::string_view text;
};
std::vector<TextLine> splitLines(std::string_view text);

// True for a line that is empty or holds only whitespace.
bool isBlank(std::string_view line);
std::string_view trim(std::string_view text);
std::vector<std::string_view> splitWhitespace(std::string_view text);

// Parses every whitespace-separated token of `text` as a finite double. On failure throws a
// DataError naming `source` and `place` and the offending token.
std::vector<double> parseDoubles(std::string_view text, const std::string& source,
                                 const std::string& place);
// As parseDoubles, and also requires exactly `count` numbers.
std::vector<double> parseDoubles(std::string_view text, std::size_t count,
                                 const std::string& source, const std::string& place);
double parseDouble(std::string_view token, const std::string& source, const std::string& place);
long long parseInteger(std::string_view token, const std::string& source, const std::string& place);

std::string lineName(std::size_t number);  // "line 12"

}  // namespace pidloc
