#pragma once
/// \file cli_run.h
/// Test helper: runs the built `georover` binary (GEOROVER_CLI) through the shell and captures its output
/// and exit code, as a user's shell would see them.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace georover_test {

/// What one CLI invocation returned.
struct CliRun {
  int exit_code;    ///< the process exit code, −1 if it did not exit normally
  std::string out;  ///< stdout, plus stderr when asked
};

/// Runs `georover ARGS`; stderr is folded into the output when with_stderr, else discarded.
inline CliRun run(const std::string& args, bool with_stderr = false) {
  const std::string cmd = std::string(GEOROVER_CLI) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(cmd.c_str(), "r");
  CliRun r{-1, {}};
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace georover_test
