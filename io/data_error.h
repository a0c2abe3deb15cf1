#pragma once
// The one error type of every reader: it names the file, the place in it and what was expected,
// so that "bad input" always reads as  <file>:<place>: expected <what>[, found <what>].

#include <stdexcept>
#include <string>

namespace pidloc {

class DataError : public std::runtime_error {
 public:
  // `place` is "line 12", "byte 160", "key 'P_rect_02'", "pixel (3, 4)" or empty for the whole
  // file.
  DataError(std::string file, std::string place, std::string expected, std::string found = "");

  const std::string& file() const { return file_; }
  const std::string& place() const { return place_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_, place_, expected_;
};

}  // namespace pidloc
