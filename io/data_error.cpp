#include "pidloc/io/data_error.h"

namespace pidloc {
namespace {
std::string formatMessage(const std::string& file, const std::string& place,
                          const std::string& expected, const std::string& found) {
  std::string message = file;
  if (!place.empty()) message += ":" + place;
  message += ": expected " + expected;
  if (!found.empty()) message += ", found " + found;
  return message;
}
}  // namespace

DataError::DataError(std::string file, std::string place, std::string expected, std::string found)
    : std::runtime_error(formatMessage(file, place, expected, found)),
      file_(std::move(file)),
      place_(std::move(place)),
      expected_(std::move(expected)) {}

}  // namespace pidloc
