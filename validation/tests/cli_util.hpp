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

// The case library of the scale-out and resume tests: three DSMC cases of a fraction of a
// second each (N = 4000, 16 layers, 8 blocks of 10, h = 6) with a profile rule and a bulk rule;
// preset `tiny` (fixed resolution) and `tiny_rules` (accuracy = "rules": each run's plan comes
// from its rules, stored in plan.json).
inline const std::vector<std::string> kRuns = {"t_1.dsmc", "t_2.dsmc", "t_3.dsmc"};
inline void make_library(const std::filesystem::path& lib) {
  std::filesystem::create_directories(lib);
  write(lib / "presets.toml",
        "[tiny]\ndescription = \"test\"\ncases = [\"t_*\"]\nmethods = [\"dsmc\"]\n"
        "[tiny_rules]\ndescription = \"test\"\ncases = [\"t_*\"]\nmethods = [\"dsmc\"]\n"
        "blocks = 8\naccuracy = \"rules\"\n");
  for (int i = 1; i <= 3; ++i)
    write(lib / ("t_" + std::to_string(i) + ".toml"),
          "description = \"test case\"\nmethods = [\"dsmc\"]\n[physics]\nd = 3\nalpha = 0.9\n"
          "T_ratio = 2.0\ndU = " +
              std::to_string(i) +
              ".0\nh = 6.0\n[sampling]\nlayers = 16\nblocks = 8\nblock_time = 10.0\n"
              "warmup_min = 20.0\nwarmup_max = 1000.0\n[dsmc]\nN = 4000\n"
              "[[rules]]\nquantity = \"Pyy_uniform\"\nreference = \"exact\"\nn_sigma = 3.0\n"
              "source = \"test\"\n"
              "[[rules]]\nquantity = \"gamma\"\nreference = \"grad\"\ntol_abs = 0.2\n"
              "source = \"test: a wide band on gamma\"\n");
}

}  // namespace cli_test
