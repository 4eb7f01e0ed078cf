// Test helpers of the scale-out tests (issue 16: plan / run-planned / collect, the Slurm and GNU
// parallel scripts, validate --mpi): a library of three short DSMC cases and comparisons of
// stored runs and reports.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "granval/sim/h5io.hpp"

namespace scaleout_test {

namespace fs = std::filesystem;

using cli_test::read;
using cli_test::write;

// Three cases of a fraction of a second each (N = 4000, 16 layers, 8 blocks of 10, h = 6) with a
// profile rule and a bulk rule; preset `tiny` (fixed resolution) and `tiny_rules` (accuracy =
// "rules": each run's plan comes from its rules, stored in plan.json).
inline const std::vector<std::string> kRuns = {"t_1.dsmc", "t_2.dsmc", "t_3.dsmc"};
inline void make_library(const fs::path& lib) {
  fs::create_directories(lib);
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

// A stored measurement without what depends on the machine's speed: every "cpu_s" and
// "wall_s" (the run's cost, at the top and in "measured") removed.
inline void drop_times(nlohmann::json& j) {
  if (j.is_object()) {
    j.erase("cpu_s");
    j.erase("wall_s");
  }
  if (j.is_structured())
    for (auto& v : j) drop_times(v);
}
inline nlohmann::json measurement_values(const fs::path& js) {
  nlohmann::json j = nlohmann::json::parse(read(js));
  drop_times(j);
  return j;
}

// Stored runs of two directories are the same run: profiles value by value (every field of
// every block and layer, wall fluxes, block times, seed, particles, collisions) and the
// measurement, apart from its CPU and wall times, key by key.
inline void expect_same_runs(const fs::path& a, const fs::path& b, const std::string& key) {
  SCOPED_TRACE(key);
  ASSERT_TRUE(fs::exists(a / (key + ".h5")));
  ASSERT_TRUE(fs::exists(b / (key + ".h5")));
  const auto pa = granval::sim::read_profiles((a / (key + ".h5")).string());
  const auto pb = granval::sim::read_profiles((b / (key + ".h5")).string());
  EXPECT_EQ(pa.meta.seed, pb.meta.seed);
  EXPECT_EQ(pa.meta.particles, pb.meta.particles);
  EXPECT_EQ(pa.meta.cost.collisions, pb.meta.cost.collisions);
  EXPECT_EQ(pa.n_blocks, pb.n_blocks);
  EXPECT_EQ(pa.data, pb.data);  // exact: the same run, bit for bit
  EXPECT_EQ(pa.t_start, pb.t_start);
  EXPECT_EQ(pa.t_end, pb.t_end);
  ASSERT_EQ(pa.wall_lo.size(), pb.wall_lo.size());
  const nlohmann::json ma = measurement_values(a / (key + ".measured.json"));
  const nlohmann::json mb = measurement_values(b / (key + ".measured.json"));
  EXPECT_TRUE(ma.contains("measured") && ma.at("measured").contains("gamma"));
  EXPECT_EQ(ma, mb) << "differences: " << nlohmann::json::diff(ma, mb).dump();
}

// The report from its transport coefficients on (the tables of coefficients, every rule's
// verdict with measured value, reference and band, sources, rule power, errors): everything but
// the header (command, date, wall time) and the CPU columns.
inline std::string report_judgement(const fs::path& report_md) {
  const std::string r = read(report_md);
  const auto at = r.find("## Transport coefficients");
  return at == std::string::npos ? "" : r.substr(at);
}

}  // namespace scaleout_test
