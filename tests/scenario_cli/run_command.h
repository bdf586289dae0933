// Test helper: runs a command line through /bin/sh and returns its exit code and its stdout and
// stderr together. Arguments are single-quoted, so any path is safe.
#ifndef SMOKE_TESTS_SCENARIO_CLI_RUN_COMMAND_H_
#define SMOKE_TESTS_SCENARIO_CLI_RUN_COMMAND_H_

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace smoke::testing {

struct CommandResult {
  int exit_code = -1;  // -1: not started or killed by a signal
  std::string output;  // stdout and stderr together
};

inline std::string ShellQuote(const std::string& arg) {
  std::string quoted = "'";
  for (char c : arg) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

// `prefix` is put before the quoted program verbatim (e.g. "env -u SMOKE_TOKEN").
inline CommandResult RunCommand(const std::string& program, const std::vector<std::string>& args,
                                const std::string& prefix = "") {
  std::string command = prefix.empty() ? "" : prefix + " ";
  command += ShellQuote(program);
  for (const std::string& arg : args) command += " " + ShellQuote(arg);
  command += " 2>&1";
  CommandResult result;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    result.output.append(buffer.data(), n);
  }
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SCENARIO_CLI_RUN_COMMAND_H_
