// Unit tests of the run driver (run_driver.hpp, sim/README.md): with a toy method whose
// physics is trivial, the phases come in order with the requested durations, the blocks'
// times follow the method's own time grid, stop_after_blocks stops and leaves a checkpoint,
// checkpoints are written at every boundary (or as rate-limited) and always at the end, a
// foreign checkpoint is refused, and resume is bit-identical; then the same resume for every
// built method through make_simulator, from a checkpoint written in the steady-state test
// phase and from one written between sampling blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/rng.hpp"
#include "granval/sim/run_driver.hpp"
#include "granval/sim/simulator.hpp"
#include "sim_expect.hpp"
#include "sim_testing.hpp"

using namespace granval;
using namespace granval::sim;
using testkit::quiet;
using testkit::tmp_path;

namespace {

// N particles at random heights with Maxwellian velocities drawn afresh at every snapshot: a
// stationary state (the steady-state test passes as soon as two test blocks are compared,
// unless the flow velocity drifts, u_x = drift·t), and walls whose exchange balances the loss
// exactly.
// `grid` > 0: the method covers only whole multiples of it (at least one).
class Toy final : public RunMethod {
 public:
  Toy(std::uint64_t seed, std::int64_t N, double grid = 0.0, double drift = 0.0)
      : seed_(seed), N_(N), grid_(grid), drift_(drift) {}

  void start_fresh() override {
    rng_.reseed(seed_);
    t_ = 0;
  }
  SegmentResult advance(double duration, Segment kind, LayerSampler* sampler,
                        const Tick& tick) override {
    const double d = grid_ > 0 ? grid_ * std::max(1.0, std::round(duration / grid_)) : duration;
    segments.push_back({kind, duration, d, sampler != nullptr});
    if (sampler) {
      for (int k = 0; k < 4; ++k) {
        for (std::int64_t i = 0; i < N_; ++i)
          sampler->add(6.0 * (rng_.uniform() - 0.5),
                       {drift_ * t_ + rng_.normal(), rng_.normal(), rng_.normal()});
        sampler->end_snapshot();
      }
    }
    t_ += d;
    tick();
    SegmentResult r;
    r.duration = d;
    r.lo.energy_in = r.hi.energy_in = d;  // per unit area: the column has area 1 below
    r.lo.momentum_in.x = 0.25 * d;
    r.hi.momentum_in.x = -0.25 * d;
    r.lo.hits = r.hi.hits = 10;
    r.dissipated = 2 * d;
    return r;
  }
  double time() const override { return t_; }
  double collisions_per_particle() const override { return t_; }
  void boundary() override { ++boundaries; }
  void end_block(int b, const LayerProfiles& out) override {
    block_ends.push_back({b, out.t_end[b] - out.t_start[b]});
  }
  void save(Checkpoint& k) override {
    ++saves;
    k.put("toy_t", t_);
    k.put_rng("toy_rng", rng_.state());
  }
  void load(const Checkpoint& k) override {
    t_ = k.get("toy_t");
    rng_.set_state(k.get_rng("toy_rng"));
  }
  std::string fingerprint() const override { return "grid=" + format_g(grid_); }
  void fill_meta(RunMeta& m) const override {
    m.steady_state += "; toy";
    m.cost.collisions = 42;
  }

  struct Call {
    Segment kind;
    double requested, covered;
    bool sampled;
  };
  std::vector<Call> segments;
  std::vector<std::pair<int, double>> block_ends;
  int boundaries = 0, saves = 0;

 private:
  std::uint64_t seed_;
  std::int64_t N_;
  double grid_, drift_;
  Rng rng_;
  double t_ = 0;
};

// Warm-up 2.5 in segments of at most block_time 1, test blocks of 8 × 1/8, 3 blocks of 1.
cases::Case toy_case(bool walls = true) {
  return testkit::make_case(
      "toy", {.T_ratio = walls ? 2.0 : 1.0, .h = 6.0, .walls = walls},
      {.layers = 3, .blocks = 3, .warmup_min = 2.5, .warmup_max = 100.0, .block_time = 1.0});
}

// 30 particles in a column of area 1, so the toy's tallies are fluxes per unit area and time.
LayerProfiles run_toy(const cases::Case& c, const RunOptions& o, Toy& toy) {
  MethodSetup s = method_setup("toy", c, 1.0, 30);
  s.area = 1.0;
  return run_driver(c, o, s, toy);
}

}  // namespace

TEST(Driver, PhasesInOrderWithRequestedDurations) {
  // The protocol of sim/README.md: warm-up segments 1, 1, 0.5 (unsampled), then test blocks of
  // 8 sampled sub-blocks of 1/8 until two are compared and found steady, then 3 sampling
  // blocks of 1 back to back from the time steady state was declared; one boundary after each
  // warm-up segment, test block and sampling block. Exact: the toy covers what is asked.
  Toy toy(1, 30);
  const LayerProfiles p = run_toy(toy_case(), quiet(1), toy);
  ASSERT_GE(toy.segments.size(), 3u + 16u + 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(toy.segments[i].kind, Segment::warmup);
    EXPECT_FALSE(toy.segments[i].sampled);
    EXPECT_EQ(toy.segments[i].requested, i < 2 ? 1.0 : 0.5);
  }
  const std::size_t n_test = toy.segments.size() - 3 - 3;
  ASSERT_EQ(n_test % 8, 0u);
  const int tests = static_cast<int>(n_test / 8);
  EXPECT_EQ(tests, 2);  // stationary: steady at the first comparison
  for (std::size_t i = 3; i < 3 + n_test; ++i) {
    EXPECT_EQ(toy.segments[i].kind, Segment::test);
    EXPECT_TRUE(toy.segments[i].sampled);
    EXPECT_EQ(toy.segments[i].requested, 0.125);
  }
  for (std::size_t i = 3 + n_test; i < toy.segments.size(); ++i)
    EXPECT_EQ(toy.segments[i].kind, Segment::sample);
  EXPECT_EQ(toy.boundaries, 3 + tests + 3);
  EXPECT_EQ(p.meta.warmup_time, 2.5 + tests * 1.0);
  EXPECT_EQ(p.meta.steady_state.rfind("steady at t = 4.5 after 2 test blocks of 1: ", 0), 0u)
      << p.meta.steady_state;
  EXPECT_NE(p.meta.steady_state.find("; toy"), std::string::npos);  // the method's suffix
  EXPECT_EQ(p.meta.cost.collisions, 42);
  EXPECT_EQ(p.meta.method, "toy");
  ASSERT_EQ(p.n_blocks, 3);
  EXPECT_EQ(p.t_start[0], p.meta.warmup_time);
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(p.t_end[b] - p.t_start[b], 1.0);
    if (b > 0) {
      EXPECT_EQ(p.t_start[b], p.t_end[b - 1]);
    }
    // Wall fluxes per unit area and time from the tallies; the hook saw every block.
    EXPECT_EQ(p.wall_lo[b].px, 0.25);
    EXPECT_EQ(p.wall_hi[b].hits, 10.0);
    EXPECT_EQ(toy.block_ends[b].first, b);
  }
  EXPECT_EQ(p.meta.block_time, 1.0);
}

TEST(Driver, NoWallsNoTestBlocks) {
  // Periodic systems skip the steady-state test: sampling starts when the warm-up ends.
  Toy toy(1, 30);
  const LayerProfiles p = run_toy(toy_case(false), quiet(1), toy);
  for (const auto& s : toy.segments) EXPECT_NE(s.kind, Segment::test);
  EXPECT_EQ(p.meta.warmup_time, 2.5);
  EXPECT_EQ(p.meta.steady_state.rfind("not applicable (walls = false", 0), 0u);
}

TEST(Driver, BlockTimesFollowTheMethodsGrid) {
  // A method whose grid is 0.3 covers 0.9 of a requested block of 1 (and 0.3 of a sub-block of
  // 1/8): the profiles record what was covered — t_end − t_start and meta.block_time 0.9 — so
  // that nothing downstream assumes the nominal block_time.
  Toy toy(1, 30, 0.3);
  const LayerProfiles p = run_toy(toy_case(), quiet(1), toy);
  EXPECT_NEAR(p.meta.block_time, 0.9, 1e-12);
  for (int b = 0; b < p.n_blocks; ++b) EXPECT_NEAR(p.t_end[b] - p.t_start[b], 0.9, 1e-12);
  for (const auto& s : toy.segments)
    if (s.kind == Segment::test) {
      EXPECT_NEAR(s.covered, 0.3, 1e-15);
    }
  EXPECT_NE(p.meta.steady_state.find("test blocks of 2.4:"), std::string::npos)
      << p.meta.steady_state;
}

TEST(Driver, StopAfterBlocksThenResumeIsBitIdentical) {
  // stop_after_blocks = 2 returns the first 2 blocks, says so, and leaves a checkpoint at the
  // end of block 2; resuming from it gives the uninterrupted run exactly (and so does resuming
  // the finished run's checkpoint).
  Toy full_toy(5, 30);
  const LayerProfiles full = run_toy(toy_case(), quiet(5), full_toy);
  RunOptions o = quiet(5);
  o.checkpoint_path = tmp_path("driver_stop.ck.h5", true);
  o.stop_after_blocks = 2;
  Toy a(5, 30);
  const LayerProfiles part = run_toy(toy_case(), o, a);
  ASSERT_EQ(part.n_blocks, 2);
  EXPECT_NE(part.meta.steady_state.find("stopped after 2 blocks (stop_after_blocks), checkpoint " +
                                        o.checkpoint_path),
            std::string::npos);
  const Checkpoint k = read_checkpoint(o.checkpoint_path);
  EXPECT_EQ(k.kind, "toy/2");
  EXPECT_EQ(k.get_int("run_blocks_done"), 2);
  o.stop_after_blocks.reset();
  o.resume = true;
  Toy b(5, 30);
  const LayerProfiles rest = run_toy(toy_case(), o, b);
  testkit::expect_identical(rest, full);
  EXPECT_TRUE(b.segments.size() == 1 && b.segments[0].kind == Segment::sample);
  // The checkpoint now holds the finished run: resuming it returns the run as it was, cost
  // included, without advancing.
  Toy c(5, 30);
  const LayerProfiles again = run_toy(toy_case(), o, c);
  testkit::expect_identical(again, full);
  EXPECT_TRUE(c.segments.empty());
  EXPECT_GE(again.meta.cost.wall_s, read_checkpoint(o.checkpoint_path).get("run_wall_s"));
  EXPECT_GT(again.meta.cost.wall_s, 0.0);
}

TEST(Driver, CheckpointAtEveryBoundaryAndAtTheEnd) {
  // checkpoint_every_s = 0 (the default): one checkpoint per boundary; the last, at the end of
  // the run, records the finished run. Rate-limited to 1e9 s: only the end of the run writes
  // one — also when the run ends in failure (no steady state), so that it can be resumed with
  // a longer warmup_max.
  RunOptions o = quiet(2);
  o.checkpoint_path = tmp_path("driver_every.ck.h5", true);
  Toy a(2, 30);
  run_toy(toy_case(), o, a);
  EXPECT_EQ(a.saves, a.boundaries);
  EXPECT_EQ(read_checkpoint(o.checkpoint_path).get_int("run_blocks_done"), 3);
  o.checkpoint_every_s = 1e9;
  Toy b(2, 30);
  run_toy(toy_case(), o, b);
  EXPECT_EQ(b.saves, 1);
  std::filesystem::remove(o.checkpoint_path);
  cases::Case never = toy_case();
  never.sampling.warmup_max = 10.0;
  Toy c(2, 30, 0.0, 1.0);  // the flow accelerates: never steady
  try {
    run_toy(never, o, c);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("toy: case toy: no steady state by t = 10.5 "
                                         "(sampling.warmup_max = 10) after 8 test blocks"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(c.saves, 1);
  EXPECT_EQ(read_checkpoint(o.checkpoint_path).get_int("run_tests"), 8);
}

TEST(Driver, RefusesForeignCheckpoints) {
  // A checkpoint of another kind (method or layout version) or of another run (fingerprint) is
  // refused with the file, what it holds and what was expected.
  RunOptions o = quiet(3);
  o.checkpoint_path = tmp_path("driver_foreign.ck.h5", true);
  Toy a(3, 30);
  run_toy(toy_case(), o, a);
  o.resume = true;
  Toy b(3, 30, 0.5);  // another grid: another fingerprint
  try {
    run_toy(toy_case(), o, b);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(o.checkpoint_path + ": checkpoint is of another run: 'toy case=toy"),
              std::string::npos)
        << w;
    EXPECT_NE(w.find("grid=0.5'"), std::string::npos) << w;
  }
  Checkpoint k = read_checkpoint(o.checkpoint_path);
  k.kind = "toy/1";
  write_checkpoint(o.checkpoint_path, k);
  Toy c(3, 30);
  try {
    run_toy(toy_case(), o, c);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(o.checkpoint_path +
                                         ": checkpoint kind 'toy/1', expected 'toy/2'"),
              std::string::npos)
        << e.what();
  }
  o.stop_after_blocks = 0;  // and a bad RunOptions value
  EXPECT_THROW(run_toy(toy_case(), o, c), std::invalid_argument);
}

TEST(DriverResume, BitIdenticalForEveryMethod) {
  // Every built method (make_simulator) resumed from a checkpoint gives its uninterrupted run
  // bit for bit: from the checkpoint a run leaves when it gives up in the steady-state test
  // phase (warmup_max after one test block), and from the one stop_after_blocks = 1 leaves.
  // Small sheared case, stiff LAMMPS contacts (t_c = 0.1 σ sqrt(m/T−)) for speed.
  cases::Case c = testkit::make_case(
      "driver_resume", {.T_ratio = 2.0, .dU = 2.0, .h = 4.0},
      {.layers = 4, .blocks = 2, .warmup_min = 1.0, .warmup_max = 200.0, .block_time = 2.0});
  c.lammps.contact_time = 0.1 * sigma_for_solid_fraction(3, c.physics.solid_fraction);
  c.lammps.steps_per_contact = 10.0;
  const std::map<std::string, std::int64_t> N = {{"dsmc", 2000}, {"edmd", 1500}, {"lammps", 200}};
  for (const std::string& name : simulator_names()) {
    SCOPED_TRACE(name);
    const auto sim = make_simulator(name);
    const LayerProfiles full = sim->run(c, quiet(4, N.at(name)));
    ASSERT_EQ(full.meta.steady_state.rfind("steady at", 0), 0u) << full.meta.steady_state;
    RunOptions o = quiet(4, N.at(name));
    o.checkpoint_path = tmp_path("driver_resume_" + name + ".ck.h5", true);
    cases::Case early = c;
    early.sampling.warmup_max = 2.0;
    EXPECT_THROW(sim->run(early, o), std::runtime_error);
    EXPECT_EQ(read_checkpoint(o.checkpoint_path).get_int("run_tests"), 1);
    o.resume = true;
    testkit::expect_identical(sim->run(c, o), full);
    std::filesystem::remove(o.checkpoint_path);
    o.resume = false;
    o.stop_after_blocks = 1;
    EXPECT_EQ(sim->run(c, o).n_blocks, 1);
    o.stop_after_blocks.reset();
    o.resume = true;
    testkit::expect_identical(sim->run(c, o), full);
  }
}

namespace {

// A method whose every segment burns `burn_s` of CPU, ticking as it goes (a pass longer than
// the budget: T_ratio = 1e300 in DSMC makes one warm-up segment endless).
class SlowToy final : public RunMethod {
 public:
  explicit SlowToy(double burn_s) : burn_s_(burn_s) {}
  void start_fresh() override { t_ = 0; }
  SegmentResult advance(double duration, Segment, LayerSampler*, const Tick& tick) override {
    const double t0 = thread_cpu_seconds();
    volatile double x = 0;
    do {
      for (int i = 0; i < 100000; ++i) x = x + 1e-9 * i;
      tick();
    } while (thread_cpu_seconds() - t0 < burn_s_);
    t_ += duration;
    SegmentResult r;
    r.duration = duration;
    return r;
  }
  double time() const override { return t_; }
  double collisions_per_particle() const override { return 0; }
  void boundary() override {}
  void end_block(int, const LayerProfiles&) override {}
  void save(Checkpoint&) override { ++saves; }
  void load(const Checkpoint&) override {}
  std::string fingerprint() const override { return "slow"; }
  void fill_meta(RunMeta&) const override {}
  int saves = 0;

 private:
  double burn_s_;
  double t_ = 0;
};

}  // namespace

TEST(Driver, CpuBudgetStopsAPassOfTheWarmUp) {
  // The budget is checked inside a pass, not only between passes: a warm-up segment of 3 s of
  // CPU under a budget of 0.3 s fails within about 0.1 s of the budget, naming it and the
  // phase, and writes no checkpoint (not at a boundary).
  SlowToy slow(3.0);
  RunOptions o = quiet(1);
  o.max_cpu_s = 0.3;
  o.checkpoint_path = tmp_path("driver_budget.ck");
  std::filesystem::remove(o.checkpoint_path);
  const double t0 = thread_cpu_seconds();
  try {
    MethodSetup s = method_setup("slow", toy_case(), 1.0, 30);
    run_driver(toy_case(), o, s, slow);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("slow: case toy: CPU budget of 0.3 s spent at t = 0 "
                                         "during the warm-up (sampling.warmup_min = 2.5), inside "
                                         "a segment (no checkpoint)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(thread_cpu_seconds() - t0, 1.5);
  EXPECT_EQ(slow.saves, 0);
  EXPECT_FALSE(std::filesystem::exists(o.checkpoint_path));
}

TEST(Driver, TheCasesOwnCpuBudgetAppliesWhenTheCallerNamesNone) {
  // sampling.max_cpu is every run's budget (issue 13, item 6): with RunOptions::max_cpu_s = 0
  // the case's 0.3 s stops the 3 s warm-up segment, and the message names the case key.
  SlowToy slow(3.0);
  cases::Case c = toy_case();
  c.sampling.max_cpu = 0.3;
  try {
    MethodSetup s = method_setup("slow", c, 1.0, 30);
    run_driver(c, quiet(1), s, slow);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CPU budget of 0.3 s (sampling.max_cpu) spent at t = 0 "
                                         "during the warm-up"),
              std::string::npos)
        << e.what();
  }
}
