// Test helper: run build/bin/granval and capture its output and exit status.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cli_test {

struct CliRun {
  int status = -1;
  std::string out;
};

// Runs build/bin/granval with `args`; out is its stdout, or only its stderr when stderr_only.
inline CliRun run_granval(const std::string& args, bool stderr_only = false) {
  const std::string cmd = std::string(GRANVAL_BINARY_DIR "/bin/granval ") + args +
                          (stderr_only ? " 2>&1 >/dev/null" : " 2>/dev/null");
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace cli_test
