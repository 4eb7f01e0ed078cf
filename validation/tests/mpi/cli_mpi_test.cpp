// `mpirun -np 2 granval validate --mpi` on loopback (issue 16, item 2), on the library of three
// short DSMC cases (scaleout_util.hpp): the datasets do not depend on P — every stored run
// (profiles value by value, measurement key by key without its CPU and wall times) and the
// report's judgement equal those of `validate -j 1` with the same seed, and the runs were really
// spread (rank 1 ran some); a rank's lost run is the only one a rerun with --reuse does again.
// Registered only where CMake found MPI and its mpiexec (validation/CMakeLists.txt).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_util.hpp"
#include "scaleout_util.hpp"

namespace fs = std::filesystem;
using cli_test::run_granval;
using namespace scaleout_test;

namespace {

// mpiexec on 2 ranks, shared memory only (no network); as root OpenMPI needs its consent.
cli_test::CliRun mpirun2(const std::string& args, bool stderr_only = false) {
  const std::string cmd =
      "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader "
      "OMPI_MCA_rmaps_base_oversubscribe=1 " GRANVAL_MPIEXEC " -np 2 " GRANVAL_BINARY_DIR
      "/bin/granval " +
      args + (stderr_only ? " 2>&1 >/dev/null" : " 2>/dev/null");
  cli_test::CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace

TEST(ValidateMpi, TwoRanksGiveTheDatasetsOfOneJob) {
  const fs::path dir = fs::path(::testing::TempDir()) / "validate_mpi";
  fs::remove_all(dir);
  make_library(dir / "cases");
  const std::string lib = " --library " + (dir / "cases").string() + " --preset tiny --no-figures";
  const auto one =
      run_granval("validate" + lib + " -j 1 --out " + (dir / "S").string() + " --json");
  ASSERT_EQ(one.status, 0) << one.out;
  const auto mpi = mpirun2("validate --mpi" + lib + " --out " + (dir / "M").string() + " --json");
  ASSERT_EQ(mpi.status, 0) << mpi.out;
  EXPECT_EQ(nlohmann::json::parse(mpi.out).at("rules"), nlohmann::json::parse(one.out).at("rules"));
  for (const auto& key : kRuns) expect_same_runs(dir / "S" / "runs", dir / "M" / "runs", key);
  const std::string judged = report_judgement(dir / "S" / "report.md");
  EXPECT_NE(judged.find("| t_2.dsmc | Pyy_uniform |"), std::string::npos);
  EXPECT_EQ(report_judgement(dir / "M" / "report.md"), judged);
}

TEST(ValidateMpi, RanksShareTheRunsAndARerunDoesOnlyTheLostOne) {
  const fs::path dir = fs::path(::testing::TempDir()) / "validate_mpi_rerun";
  fs::remove_all(dir);
  make_library(dir / "cases");
  const fs::path runs = dir / "M" / "runs";
  const std::string cmd = "validate --mpi --reuse --library " + (dir / "cases").string() +
                          " --preset tiny --no-figures --out " + (dir / "M").string();
  const auto first = mpirun2(cmd, true);
  ASSERT_EQ(first.status, 0) << first.out;
  for (const auto& key : kRuns)
    EXPECT_NE(first.out.find("done] " + key + ": ok (rank "), std::string::npos) << first.out;
  EXPECT_NE(first.out.find(": ok (rank 1,"), std::string::npos) << "rank 1 ran nothing:\n"
                                                                << first.out;
  // A rank died during t_2: its run is lost, the others are stored.
  fs::remove(runs / "t_2.dsmc.h5");
  fs::remove(runs / "t_2.dsmc.measured.json");
  const auto t1 = fs::last_write_time(runs / "t_1.dsmc.h5");
  const auto t3 = fs::last_write_time(runs / "t_3.dsmc.measured.json");
  const auto again = mpirun2(cmd, true);
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_TRUE(fs::exists(runs / "t_2.dsmc.h5"));
  EXPECT_EQ(fs::last_write_time(runs / "t_1.dsmc.h5"), t1) << "a stored run was redone";
  EXPECT_EQ(fs::last_write_time(runs / "t_3.dsmc.measured.json"), t3);
  EXPECT_NE(again.out.find("(stored run (reused))"), std::string::npos) << again.out;
}

TEST(ValidateMpi, BadInputIsOneLineAndStatus2) {
  const auto j = run_granval("validate --mpi -j 2 --preset ci", true);
  EXPECT_EQ(j.status, 2);
  EXPECT_EQ(j.out,
            "granval: error: --mpi runs one run at a time per rank: drop -j and start one rank per "
            "core (mpirun -np P)\n");
  // A bad case selection under mpirun: every rank stops, one status 2.
  const fs::path dir = fs::path(::testing::TempDir()) / "validate_mpi_bad";
  fs::remove_all(dir);
  make_library(dir / "cases");
  const auto none = mpirun2("validate --mpi --library " + (dir / "cases").string() +
                                " --preset tiny --cases 'nothing*' --out " + (dir / "M").string(),
                            true);
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.out.find("no case selected"), std::string::npos) << none.out;
}
