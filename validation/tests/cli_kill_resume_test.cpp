// Kill and resume (issue 13, item 5): `granval run --checkpoint` killed with SIGKILL at
// increasing moments — during warm-up, the steady-state test, sampling, and (by the spread of
// the moments) while a checkpoint is being written — then resumed with --resume until it
// finishes, gives layer profiles bit-identical to an uninterrupted run with the same seed: no
// sample lost or counted twice. A kill can never leave a half-written checkpoint or output in
// place (both are written to a temporary name and renamed), so every resume reads a whole one.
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

#include "granval/sim/h5io.hpp"

namespace fs = std::filesystem;
using cli_test::spawn;

namespace {

const std::string kGranval = GRANVAL_BINARY_DIR "/bin/granval";

// The small DSMC run of the test (about a second): system A, N = 2000, 6 blocks of 5.
std::vector<std::string> run_args(const std::string& out, const std::string& ck, bool resume) {
  std::vector<std::string> a = {kGranval,
                                "run",
                                GRANVAL_SOURCE_DIR "/cases/system_A.toml",
                                "--N",
                                "2000",
                                "--seed",
                                "11",
                                "--quiet",
                                "--set",
                                "sampling.blocks=6",
                                "--set",
                                "sampling.block_time=5.0",
                                "--set",
                                "sampling.warmup_min=20.0",
                                "--out",
                                out,
                                "--checkpoint",
                                ck};
  if (resume) a.push_back("--resume");
  return a;
}

// Waits up to `after` for the child; kills it with SIGKILL if it is still running. Returns the
// exit status if it finished, -1 if it was killed.
int run_or_kill(pid_t pid, std::chrono::milliseconds after) {
  const auto until = std::chrono::steady_clock::now() + after;
  int st = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &st, 0);
  return -1;
}

void expect_identical(const granval::sim::LayerProfiles& a, const granval::sim::LayerProfiles& b) {
  ASSERT_EQ(a.n_blocks, b.n_blocks);
  ASSERT_EQ(a.n_layers, b.n_layers);
  for (std::size_t f = 0; f < a.data.size(); ++f) EXPECT_EQ(a.data[f], b.data[f]) << "field " << f;
  EXPECT_EQ(a.t_start, b.t_start);
  EXPECT_EQ(a.t_end, b.t_end);
  EXPECT_EQ(a.meta.warmup_time, b.meta.warmup_time);
  EXPECT_EQ(a.meta.steady_state, b.meta.steady_state);
  ASSERT_EQ(a.wall_lo.size(), b.wall_lo.size());
  for (std::size_t i = 0; i < a.wall_lo.size(); ++i) {
    EXPECT_EQ(a.wall_lo[i].px, b.wall_lo[i].px) << "block " << i;
    EXPECT_EQ(a.wall_hi[i].energy, b.wall_hi[i].energy) << "block " << i;
  }
}

}  // namespace

TEST(KillResume, SigkillAtManyMomentsThenResumeIsBitIdentical) {
  const fs::path dir = fs::path(::testing::TempDir()) / "kill_resume";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string ref = (dir / "ref.h5").string(), ref_ck = (dir / "ref.ck").string();
  const std::string out = (dir / "out.h5").string(), ck = (dir / "run.ck").string();
  // The uninterrupted run, timed: the kills are spread over its duration.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_or_kill(spawn(run_args(ref, ref_ck, false)), std::chrono::minutes(5)), 0);
  const auto full = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - t0);
  // Kill after 15%, 30%, … of the full duration (each resume starts from the last checkpoint,
  // so the run advances by whatever the previous attempt saved), at most 12 kills, then let it
  // finish.
  int kills = 0, status = -1;
  for (int attempt = 0; attempt < 40 && status != 0; ++attempt) {
    const auto after = kills < 12 ? std::max(std::chrono::milliseconds(30), full * (15 + 7 * kills) / 100)
                                  : std::chrono::milliseconds(std::chrono::minutes(5));
    status = run_or_kill(spawn(run_args(out, ck, attempt > 0)), after);
    if (status == -1) ++kills;
    ASSERT_NE(status, 1) << "a resume failed after " << kills << " kills";
    ASSERT_NE(status, 2) << "a resume was refused (bad checkpoint?) after " << kills << " kills";
    // A killed run leaves no output at the output path, or a whole one (killed after the
    // rename, while measuring): never a half-written file.
    if (status == -1 && fs::exists(out)) {
      EXPECT_NO_THROW(granval::sim::read_profiles(out)) << "half-written output after a kill";
    }
  }
  ASSERT_EQ(status, 0);
  std::printf("uninterrupted run %lld ms; %d kills before the resumed run finished\n",
              static_cast<long long>(full.count()), kills);
  EXPECT_GE(kills, 3) << "the run finished before it could be killed three times";
  expect_identical(granval::sim::read_profiles(ref), granval::sim::read_profiles(out));
}
