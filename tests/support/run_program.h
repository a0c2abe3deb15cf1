#pragma once
// Runs the built `pidloc` program (PIDLOC_BINARY_DIR/bin/pidloc) with arguments, as a user's
// shell would, and returns its exit status and everything it printed.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace pidloc::testing {

struct ProgramResult {
  int status = 0;
  std::string output;  // stdout and stderr together
};

// Any shell command line (a script that starts pidloc, say).
inline ProgramResult runCommand(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  ProgramResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

inline ProgramResult runPidloc(const std::string& arguments) {
  return runCommand(std::string(PIDLOC_BINARY_DIR) + "/bin/pidloc " + arguments);
}

}  // namespace pidloc::testing
