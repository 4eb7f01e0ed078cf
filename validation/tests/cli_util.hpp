// Test helper: run build/bin/granval and capture its output and exit status.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace cli_test {

// A small text file written (a test's case library) and read back whole.
inline void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}
inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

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

// Starts args[0] with args (stdout and stderr to /dev/null) and returns its pid: for tests that
// kill it (SIGKILL) at a chosen moment.
inline pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace cli_test
