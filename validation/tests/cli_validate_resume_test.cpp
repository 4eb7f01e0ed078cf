// An interrupted `granval validate` (issue 13, item 5): killed with SIGKILL once its first run
// is stored, then rerun with --reuse, it redoes only what was not finished — the stored run is
// not simulated again (its files are untouched) and the others are completed. A small library
// of three short DSMC cases is written for the test.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"

namespace fs = std::filesystem;
using cli_test::make_library;
using cli_test::spawn;
using cli_test::write;

namespace {

const std::string kGranval = GRANVAL_BINARY_DIR "/bin/granval";

int wait_exit(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

TEST(ValidateResume, KilledValidateRerunWithReuseRedoesOnlyWhatWasNotFinished) {
  const fs::path dir = fs::path(::testing::TempDir()) / "validate_resume";
  fs::remove_all(dir);
  const fs::path lib = dir / "cases", runs = dir / "runs";
  make_library(lib);
  const std::vector<std::string> args = {
      kGranval, "validate",     "--library", lib.string(),  "--preset",     "tiny", "-j", "1",
      "--runs", runs.string(),  "--out",     (dir / "out").string(), "--no-report",
      "--no-theory", "--simulate-only"};
  // Kill as soon as the first run is stored (its measurement is written after its profiles).
  const pid_t pid = spawn(args);
  const fs::path first = runs / "t_1.dsmc.measured.json";
  const auto until = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!fs::exists(first) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(fs::exists(first)) << "the first run was never stored";
  ASSERT_TRUE(fs::exists(runs / "t_1.dsmc.h5"));
  if (fs::exists(runs / "t_3.dsmc.measured.json")) GTEST_SKIP() << "all runs ended before the kill";
  const auto stamp = fs::last_write_time(runs / "t_1.dsmc.h5");
  const auto stamp_js = fs::last_write_time(first);
  // The rerun with --reuse completes the others and leaves the stored run alone.
  std::vector<std::string> again = args;
  again.push_back("--reuse");
  ASSERT_EQ(wait_exit(spawn(again)), 0);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_TRUE(fs::exists(runs / ("t_" + std::to_string(i) + ".dsmc.h5"))) << i;
    EXPECT_TRUE(fs::exists(runs / ("t_" + std::to_string(i) + ".dsmc.measured.json"))) << i;
  }
  EXPECT_EQ(fs::last_write_time(runs / "t_1.dsmc.h5"), stamp) << "the stored run was redone";
  EXPECT_EQ(fs::last_write_time(first), stamp_js);
}
