// Test helpers of the scale-out tests (issue 16: plan / run-planned / collect, the Slurm and GNU
// parallel scripts, validate --mpi): comparisons of stored runs and reports (the library of
// three short DSMC cases is cli_util.hpp's make_library).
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

using cli_test::kRuns;
using cli_test::make_library;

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
