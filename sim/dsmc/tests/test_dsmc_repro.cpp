// Reproducibility (DESIGN): the same seed and settings give bit-identical HDF5 datasets, and a
// run stopped after k blocks (RunOptions::stop_after_blocks) and resumed from its checkpoint
// gives exactly the uninterrupted run's profiles and wall fluxes. Also: d = 2 sheared runs,
// a particle number given in RunOptions is range-checked by the case loader's checker, and a
// run that cannot become steady fails at warmup_max with a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "granval/cases/load.hpp"
#include "granval/sim/checkpoint.hpp"
#include "granval/sim/dsmc.hpp"
#include "granval/sim/h5io.hpp"
#include "sim_expect.hpp"
#include "sim_testing.hpp"

using namespace granval::sim;
using namespace granval::sim::testkit;

namespace {

granval::cases::Case small_sheared(int d) {
  auto c = system_A(
      {.layers = 10, .blocks = 6, .warmup_min = 40.0, .warmup_max = 1000.0, .block_time = 10.0});
  c.name = "small_sheared_d" + std::to_string(d);
  c.physics.d = d;
  return c;
}

}  // namespace

// Two runs with seed 5 → identical datasets after an HDF5 round trip; seed 6 differs.
TEST(DsmcRepro, SameSeedSameHdf5Datasets) {
  const auto c = small_sheared(3);
  DsmcSimulator s;
  const std::string f1 = tmp_path("dsmc_seed_a.h5"), f2 = tmp_path("dsmc_seed_b.h5");
  write_profiles(f1, s.run(c, quiet(5, 3000)));
  write_profiles(f2, s.run(c, quiet(5, 3000)));
  expect_identical(read_profiles(f1), read_profiles(f2));
  const LayerProfiles other = s.run(c, quiet(6, 3000));
  EXPECT_NE(other.data[static_cast<int>(Field::T)],
            read_profiles(f1).data[static_cast<int>(Field::T)]);
}

// One run on 1, 2 and 3 threads → identical profiles and wall fluxes (per-cell random streams,
// per-cell sums merged in cell order); also with a thread count above the number of cells, and
// with a snapshot in every step (the pass after the snapshot) and the Lees–Edwards wrap.
TEST(DsmcRepro, ResultsDoNotDependOnTheThreadCount) {
  auto c = small_sheared(3);
  c.sampling.blocks = 3;
  DsmcSimulator s;
  const LayerProfiles one = s.run(c, quiet(7, 3000));
  for (int threads : {2, 3}) {
    RunOptions o = quiet(7, 3000);
    o.threads = threads;
    expect_identical(one, s.run(c, o));
  }
  auto usf = make_case("usf", {.alpha = 0.9, .T_ratio = 1.0, .dU = 3.24, .h = 10.0, .walls = false},
                       {.layers = 10, .blocks = 2, .warmup_min = 5.0, .block_time = 2.0});
  usf.sampling.sample_interval = 2e-4;  // the least allowed: a snapshot every step
  const LayerProfiles usf1 = s.run(usf, quiet(7, 400));
  RunOptions o = quiet(7, 400);
  o.threads = 64;  // more threads than cells: some get none
  expect_identical(usf1, s.run(usf, o));
}

// Stop after 2 of 6 blocks (checkpoint written), resume → identical to the uninterrupted run.
TEST(DsmcRepro, ResumeEqualsUninterruptedRun) {
  const auto c = small_sheared(3);
  DsmcSimulator s;
  const LayerProfiles full = s.run(c, quiet(9, 3000));
  const std::string ck = tmp_path("dsmc_resume.ck.h5", true);
  RunOptions o = quiet(9, 3000);
  o.checkpoint_path = ck;
  o.stop_after_blocks = 2;
  const LayerProfiles part = s.run(c, o);
  EXPECT_EQ(part.n_blocks, 2);
  EXPECT_NE(part.meta.steady_state.find("stopped after 2 blocks"), std::string::npos);
  ASSERT_TRUE(std::filesystem::exists(ck));
  o.stop_after_blocks.reset();
  o.resume = true;
  const LayerProfiles resumed = s.run(c, o);
  expect_identical(full, resumed);
  // A checkpoint of another run is refused, naming the file.
  RunOptions wrong = o;
  wrong.seed = 10;
  try {
    s.run(c, wrong);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(ck), std::string::npos) << e.what();
  }
}

// A checkpoint whose fingerprint matches but whose arrays are corrupted (a NaN velocity, a
// particle outside the channel, short wall-flux arrays, a negative clock) is refused with a
// CheckpointMismatch naming the key (issue 13), never used.
TEST(DsmcRepro, CorruptedCheckpointIsRefused) {
  const auto c = small_sheared(3);
  DsmcSimulator s;
  const std::string ck = tmp_path("dsmc_corrupt.ck.h5", true);
  RunOptions o = quiet(9, 3000);
  o.checkpoint_path = ck;
  o.stop_after_blocks = 2;
  s.run(c, o);
  const Checkpoint good = read_checkpoint(ck);
  o.stop_after_blocks.reset();
  o.resume = true;
  const auto refused = [&](auto corrupt, const std::string& key) {
    Checkpoint k = good;
    corrupt(k);
    write_checkpoint(ck, k);
    try {
      s.run(c, o);
      ADD_FAILURE() << key << ": no throw";
    } catch (const CheckpointMismatch& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused([](Checkpoint& k) { k.f64["vx"][7] = std::nan(""); }, "vx[7]");
  refused([](Checkpoint& k) { k.f64["y"][3] = 1e3; }, "y[3]");
  refused([](Checkpoint& k) { k.f64["walls_lo"].resize(3); }, "walls_lo");
  refused([](Checkpoint& k) { k.f64["t"] = {-1.0}; }, "t[0]");
  refused([](Checkpoint& k) { k.f64["vz"].pop_back(); }, "particle count");
  // The untouched checkpoint still resumes.
  write_checkpoint(ck, good);
  EXPECT_EQ(s.run(c, o).n_blocks, 6);
}

// d = 2 disks: a sheared heated run reaches steady state with uniform P_xy (layer means within
// 4.5 block standard errors + 1% cell-size effect of their mean; statistical + discretisation
// as in DsmcBalances) and v_z ≡ 0.
TEST(DsmcRepro, TwoDimensionalShearRuns) {
  auto c = small_sheared(2);
  c.sampling.blocks = 10;
  DsmcSimulator s;
  const LayerProfiles p = s.run(c, quiet(11, 4000));
  EXPECT_NE(p.meta.steady_state.find("steady at"), std::string::npos);
  double m = 0;
  for (int k = 0; k < p.n_layers; ++k) m += p.mean(Field::Pxy, k) / p.n_layers;
  EXPECT_LT(m, 0.0);
  for (int k = 0; k < p.n_layers; ++k) {
    const Stat s1 = layer_stat(p, Field::Pxy, k);
    EXPECT_NEAR(s1.mean, m, 4.5 * s1.err + 0.01 * std::abs(m)) << "layer " << k;
    EXPECT_EQ(p.mean(Field::Pzz, k), 0.0);
    EXPECT_EQ(p.mean(Field::uz, k), 0.0);
  }
}

// RunOptions::N goes through the case loader's checker (cases::check_case): one message naming
// the key and the allowed range, the loader's own; the simulator has no checks of its own.
TEST(DsmcRepro, ParticleOverrideIsRangeCheckedByTheLoader) {
  DsmcSimulator s;
  auto c = small_sheared(3);
  c.dsmc.dt_per_tcoll = 2.0;
  try {
    s.run(c, quiet(1, 3000));
    FAIL() << "no throw";
  } catch (const granval::cases::CaseError& e) {
    EXPECT_NE(
        std::string(e.what()).find("dsmc.dt_per_tcoll = 2, expected 0.001 <= dt_per_tcoll <= 1"),
        std::string::npos)
        << e.what();
  }
  c = small_sheared(3);
  try {
    s.run(c, quiet(1, 50));  // N too small for 10 layers
    FAIL() << "no throw";
  } catch (const granval::cases::CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("dsmc.N = 50, expected N >= 100"), std::string::npos)
        << e.what();
  }
}

// warmup_max shorter than two test blocks: no steady state can be declared → runtime_error.
TEST(DsmcRepro, NoSteadyStateByWarmupMaxFails) {
  auto c = small_sheared(3);
  c.sampling.warmup_min = 10;
  c.sampling.warmup_max = 15;
  DsmcSimulator s;
  try {
    s.run(c, quiet(1, 2000));
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no steady state by t ="), std::string::npos) << e.what();
  }
}
