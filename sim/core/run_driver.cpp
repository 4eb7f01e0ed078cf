// The run driver (run_driver.hpp; protocol, checkpoint cadence and keys in sim/README.md).
// One loop: each pass is a warm-up segment, a whole steady-state test block or a sampling
// block, and ends at a boundary, where the method is told (RunMethod::boundary), CPU and wall
// time are booked and a checkpoint may be written. A phase change (warm-up over, steady state
// found) happens between passes and is not a boundary of its own.
#include "granval/sim/run_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "granval/sim/progress.hpp"
#include "granval/sim/steady_state.hpp"
#include "granval/version.hpp"

namespace granval::sim {

// Runs of `granval validate -j 2` share the process: std::clock() would charge each run with both.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

namespace {

// Layout version of the checkpoints the driver writes: kind "<method>/<version>".
constexpr int kCheckpointVersion = 2;

enum class Phase : int { warmup, test, sampling, done };

// A wall's tallies over `duration` as fluxes per unit area and time.
WallFlux wall_flux(const WallTally& t, double area, double duration) {
  const double s = 1.0 / (area * duration);
  return {t.momentum_in.x * s, t.momentum_in.y * s, t.energy_in * s,
          static_cast<double>(t.hits) * s};
}

class Driver {
 public:
  Driver(const cases::Case& c, const RunOptions& opt, const MethodSetup& s, RunMethod& m)
      : c_(c),
        opt_(opt),
        s_(s),
        m_(m),
        sampler_(s.geometry.d, s.geometry.h, c.sampling.layers, s.geometry.n_mean, s.particles),
        kind_(s.name + "/" + std::to_string(kCheckpointVersion)),
        capacity_(opt.check ? opt.max_blocks : c.sampling.blocks) {
    out_.resize(capacity_, c.sampling.layers);
    for (int k = 0; k <= c.sampling.layers; ++k)
      out_.y_edges.push_back(s.geometry.y_lo + s.geometry.h * k / c.sampling.layers);
    block_duration_ = c.sampling.block_time;
    expected_blocks_ = c.sampling.blocks;
  }

  LayerProfiles run() {
    cpu0_ = thread_cpu_seconds() + m_.helper_cpu_s();
    wall0_ = std::chrono::steady_clock::now();
    const bool resume = opt_.resume && !opt_.checkpoint_path.empty() &&
                        std::filesystem::exists(opt_.checkpoint_path);
    if (resume)
      load(read_checkpoint(opt_.checkpoint_path));
    else
      m_.start_fresh();
    Progress progress(s_.name + " " + c_.name, opt_.progress);
    prog_ = &progress;
    last_ck_ = std::chrono::steady_clock::now();
    bool stopped = false;
    const cases::Sampling& sm = c_.sampling;
    // Warm-up ends at warmup_min up to round-off of the segment ends (t0 + (warmup_min − t0)).
    const double t_eps = 1e-9 * sm.block_time;
    while (phase_ != Phase::done) {
      if (phase_ == Phase::warmup) {
        if (m_.time() >= sm.warmup_min - t_eps) {
          phase_ = s_.geometry.walls ? Phase::test : Phase::sampling;
          if (!s_.geometry.walls) {
            warmup_time_ = m_.time();
            steady_text_ =
                "not applicable (walls = false: homogeneous cooling); sampling from t = " +
                format_g(warmup_time_);
          }
          continue;
        }
        advance(std::min(sm.block_time, sm.warmup_min - m_.time()), Segment::warmup, false);
      } else if (phase_ == Phase::test) {
        if (m_.time() >= sm.warmup_max) fail_unsteady();
        test_block();
      } else {
        sampling_block();
        if (opt_.stop_after_blocks && blocks_done_ == *opt_.stop_after_blocks &&
            phase_ != Phase::done)
          stopped = true;
      }
      m_.boundary();
      book_time();
      if (opt_.max_cpu_s > 0 && cpu_s_ >= opt_.max_cpu_s && phase_ != Phase::done) budget_spent();
      if (!opt_.checkpoint_path.empty() &&
          (stopped || phase_ == Phase::done || since(last_ck_) >= opt_.checkpoint_every_s))
        save();
      if (stopped) break;
    }
    progress.finish(m_.time(), m_.collisions_per_particle());
    prog_ = nullptr;
    book_time();
    LayerProfiles p = out_;
    if (blocks_done_ < capacity_) p.keep_blocks(blocks_done_);
    fill_meta(p.meta, stopped);
    return p;
  }

 private:
  static double since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

  void book_time() {
    cpu_s_ = cpu_base_ + thread_cpu_seconds() + m_.helper_cpu_s() - cpu0_;
    wall_s_ = wall_base_ + since(wall0_);
  }

  // One segment of the method, with the progress line ticking; with `sample`, into sampler_.
  SegmentResult advance(double duration, Segment kind, bool sample) {
    const RunMethod::Tick tick = [this, kind] {
      check_budget_in_pass();
      const double t = m_.time();
      const double total =
          (phase_ == Phase::sampling ? warmup_time_ : std::max(t, c_.sampling.warmup_min)) +
          expected_blocks_ * c_.sampling.block_time;
      prog_->update(segment_name(kind).data(), t, m_.collisions_per_particle(),
                    std::min(1.0, t / total));
    };
    const SegmentResult r = m_.advance(duration, kind, sample ? &sampler_ : nullptr, tick);
    if (!(r.duration > 0))
      throw std::logic_error(s_.name + ": a segment of zero duration (method time grid)");
    return r;
  }

  // Closes block b of `out` from the sampler and the segment's tallies; returns the energy
  // dissipated per unit area and time.
  double close_block(const SegmentResult& r, int b, LayerProfiles& out) {
    if (sampler_.snapshots() < 1)
      throw std::runtime_error(s_.name + ": case " + c_.name + ": a block of " +
                               format_g(r.duration) +
                               " got no snapshot (sampling.sample_interval "
                               "= " +
                               format_g(c_.sampling.sample_interval) + ")");
    sampler_.end_block(r.duration, b, out);
    out.wall_lo[b] = wall_flux(r.lo, s_.area, r.duration);
    out.wall_hi[b] = wall_flux(r.hi, s_.area, r.duration);
    return r.dissipated / (s_.area * r.duration);
  }

  // kSubBlocks sub-blocks into one TestBlock, compared with the previous one (steady_state.hpp).
  void test_block() {
    LayerProfiles sub;
    sub.resize(kSubBlocks, c_.sampling.layers);
    std::vector<double> diss(kSubBlocks);
    double test_time = 0;
    for (int s = 0; s < kSubBlocks; ++s) {
      const SegmentResult r = advance(c_.sampling.block_time / kSubBlocks, Segment::test, true);
      diss[s] = close_block(r, s, sub);
      test_time += r.duration;
    }
    const TestBlock tb = summarize(sub, diss);
    ++tests_;
    if (have_prev_) {
      const SteadyCriterion crit{4.0, 4.0, s_.geometry.walls};
      const SteadyVerdict v = compare(prev_, tb, crit);
      last_verdict_ = v.text;
      if (v.steady) {
        phase_ = Phase::sampling;
        warmup_time_ = m_.time();
        steady_text_ = "steady at t = " + format_g(warmup_time_) + " after " +
                       std::to_string(tests_) + " test blocks of " + format_g(test_time) + ": " +
                       v.text;
      }
    }
    prev_ = tb;
    have_prev_ = true;
  }

  void sampling_block() {
    const int b = blocks_done_;
    const double t0 = m_.time();
    const SegmentResult r = advance(c_.sampling.block_time, Segment::sample, true);
    close_block(r, b, out_);
    out_.t_start[b] = t0;
    out_.t_end[b] = m_.time();
    block_duration_ = r.duration;
    m_.end_block(b, out_);
    ++blocks_done_;
    if (!opt_.check) {
      if (blocks_done_ == capacity_) end_sampling("sampling.blocks = " + std::to_string(capacity_));
      return;
    }
    if (blocks_done_ < c_.sampling.blocks) return;
    LayerProfiles so_far = out_;
    so_far.keep_blocks(blocks_done_);
    book_time();
    fill_meta(so_far.meta, false);
    const RunOptions::SamplingCheck v = opt_.check(so_far);
    if (v.fraction > 0)
      expected_blocks_ =
          std::clamp(blocks_done_ / v.fraction, double(blocks_done_), double(capacity_));
    if (!v.enough && blocks_done_ >= next_note_) {
      // What holds the run, at block counts growing by 25%.
      prog_->message("not enough after " + std::to_string(blocks_done_) + " blocks: " + v.note);
      next_note_ = std::max(blocks_done_ + 1, static_cast<int>(std::ceil(1.25 * blocks_done_)));
    }
    if (v.enough)
      end_sampling("enough after " + std::to_string(blocks_done_) + " blocks: " + v.note);
    else if (blocks_done_ == capacity_)
      end_sampling("not enough after the most blocks allowed (" + std::to_string(capacity_) +
                   "): " + v.note);
  }

  void end_sampling(std::string why) {
    phase_ = Phase::done;
    stop_ = std::move(why);
  }

  // The CPU budget is spent: sampling ends with the blocks there are, or the run fails.
  // at_boundary: between passes (a checkpoint may be written), else inside one (none).
  void budget_spent(bool at_boundary = true) {
    const std::string budget = "CPU budget of " + format_g(opt_.max_cpu_s) + " s" +
                               (opt_.max_cpu_s == c_.sampling.max_cpu ? " (sampling.max_cpu)" : "");
    if (phase_ == Phase::sampling && blocks_done_ >= 2) {
      end_sampling(budget + " reached after " + std::to_string(blocks_done_) + " blocks");
      return;
    }
    if (at_boundary && !opt_.checkpoint_path.empty()) save();  // resumable with a larger budget
    std::string where;
    if (phase_ == Phase::warmup)
      where = "during the warm-up (sampling.warmup_min = " + format_g(c_.sampling.warmup_min) + ")";
    else if (phase_ == Phase::test)
      where = "before steady state (" + last_verdict_ + ")";
    else
      where = "before 2 sampling blocks";
    throw std::runtime_error(s_.name + ": case " + c_.name + ": " + budget +
                             " spent at t = " + format_g(m_.time()) + " " + where +
                             (at_boundary ? "" : ", inside a segment (no checkpoint)"));
  }

  // The budget inside a pass (from the progress tick, at most every 0.1 s of wall time): a pass
  // can take longer than the whole budget (one warm-up segment is block_time long). A sampling
  // block after two whole ones is left to finish: the budget then ends sampling at its end.
  void check_budget_in_pass() {
    if (!(opt_.max_cpu_s > 0) || (phase_ == Phase::sampling && blocks_done_ >= 2)) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_budget_check_ < std::chrono::milliseconds(100)) return;
    last_budget_check_ = now;
    book_time();
    if (cpu_s_ >= opt_.max_cpu_s) budget_spent(false);
  }

  [[noreturn]] void fail_unsteady() {
    book_time();
    if (!opt_.checkpoint_path.empty()) save();  // the end of the run: resumable with more time
    throw std::runtime_error(
        s_.name + ": case " + c_.name + ": no steady state by t = " + format_g(m_.time()) +
        " (sampling.warmup_max = " + format_g(c_.sampling.warmup_max) + ") after " +
        std::to_string(tests_) + " test blocks; last test: " + last_verdict_);
  }

  std::string fingerprint() const {
    const cases::Physics& ph = c_.physics;
    const cases::Sampling& sm = c_.sampling;
    return s_.name + " case=" + c_.name + " d=" + std::to_string(ph.d) +
           " alpha=" + format_g(ph.alpha) + " T_ratio=" + format_g(ph.T_ratio) +
           " dU=" + format_g(ph.dU) + " U_mean=" + format_g(ph.U_mean) + " h=" + format_g(ph.h) +
           " walls=" + std::to_string(ph.walls) + " N=" + std::to_string(s_.particles) +
           " layers=" + std::to_string(sm.layers) + " blocks=" + std::to_string(sm.blocks) +
           " block_time=" + format_g(sm.block_time) +
           (opt_.check ? " max_blocks=" + std::to_string(capacity_) : std::string()) +
           " sample_interval=" + format_g(sm.sample_interval) +
           (sm.start == cases::Sampling::Start::linear ? " start=linear" : " start=theory") +
           " seed=" + std::to_string(opt_.seed) + " " + m_.fingerprint();
  }

  // Driver keys, merged with the method's (which must not use them).
  void save() {
    Checkpoint k;
    m_.save(k);
    Checkpoint d;
    d.kind = kind_;
    d.str["fingerprint"] = fingerprint();
    d.str["run_steady_state"] = steady_text_;
    d.str["run_last_verdict"] = last_verdict_;
    d.put_int("run_phase", static_cast<int>(phase_));
    d.put_int("run_blocks_done", blocks_done_);
    d.put_int("run_tests", tests_);
    d.put_int("run_have_prev", have_prev_ ? 1 : 0);
    d.put_test_block("run_prev", prev_);
    d.put("run_warmup_time", warmup_time_);
    d.put("run_block_duration", block_duration_);
    d.put("run_expected_blocks", expected_blocks_);
    d.str["run_stop"] = stop_;
    d.put("run_cpu_s", cpu_s_);
    d.put("run_wall_s", wall_s_);
    d.put_sampler("run_sampler", sampler_);
    d.put_profiles(out_);
    merge(d.f64, k.f64);
    merge(d.i64, k.i64);
    merge(d.u64, k.u64);
    merge(d.str, k.str);
    k.kind = d.kind;
    write_checkpoint(opt_.checkpoint_path, k);
    last_ck_ = std::chrono::steady_clock::now();
  }

  template <class M>
  void merge(const M& from, M& into) const {
    for (const auto& [key, v] : from)
      if (!into.emplace(key, v).second)
        throw std::logic_error(s_.name + ": checkpoint key '" + key + "' used by the method");
  }

  void load(const Checkpoint& k) {
    const std::string& path = opt_.checkpoint_path;
    if (k.kind != kind_)
      throw CheckpointMismatch(path + ": checkpoint kind '" + k.kind + "', expected '" + kind_ +
                               "'");
    if (k.text("fingerprint") != fingerprint())
      throw CheckpointMismatch(path + ": checkpoint is of another run: '" + k.text("fingerprint") +
                               "', this run: '" + fingerprint() + "'");
    try {
      m_.load(k);
      load_driver(k);
    } catch (const CheckpointMismatch& e) {
      throw CheckpointMismatch(path + ": " + e.what());
    }
  }

  void load_driver(const Checkpoint& k) {
    steady_text_ = k.text("run_steady_state");
    last_verdict_ = k.text("run_last_verdict");
    phase_ = static_cast<Phase>(k.get_int("run_phase"));
    blocks_done_ = static_cast<int>(k.get_int("run_blocks_done"));
    tests_ = static_cast<int>(k.get_int("run_tests"));
    have_prev_ = k.get_int("run_have_prev") != 0;
    prev_ = k.get_test_block("run_prev");
    warmup_time_ = k.get("run_warmup_time");
    block_duration_ = k.get("run_block_duration");
    expected_blocks_ = k.get("run_expected_blocks");
    stop_ = k.text("run_stop");
    cpu_base_ = k.get("run_cpu_s");
    wall_base_ = k.get("run_wall_s");
    using I = std::int64_t;
    require_in(std::vector<I>{k.get_int("run_phase")}, I{0}, I{static_cast<int>(Phase::done)},
               "run_phase");
    require_in(std::vector<I>{blocks_done_}, I{0}, I{capacity_}, "run_blocks_done");
    require_in(std::vector<I>{tests_}, I{0}, I{std::numeric_limits<int>::max()}, "run_tests");
    require_in(std::vector<double>{warmup_time_, block_duration_, cpu_base_, wall_base_}, 0.0,
               std::numeric_limits<double>::max(),
               "run_warmup_time, run_block_duration, run_cpu_s, run_wall_s");
    k.get_sampler("run_sampler", sampler_);
    k.get_profiles(out_);
  }

  void fill_meta(RunMeta& m, bool stopped) const {
    const Geometry& g = s_.geometry;
    m.case_name = c_.name;
    m.method = s_.name;
    m.version = std::string(GRANVAL_VERSION) + " (" + granval::git_commit() + ")";
    m.seed = opt_.seed;
    m.d = g.d;
    m.alpha = g.alpha;
    m.h = g.h;
    m.T_lo = g.T_lo, m.T_hi = g.T_hi, m.U_lo = g.U_lo, m.U_hi = g.U_hi;
    m.T_ratio = c_.physics.T_ratio;
    m.dU = c_.physics.dU;
    m.n_mean = g.n_mean;
    m.sigma = g.sigma;
    m.particles = s_.particles;
    m.warmup_time = warmup_time_;
    m.block_time = block_duration_;
    m.steady_state = steady_text_;
    m.start = s_.start ? s_.start->description() : std::string();
    m.stop = stop_;
    m.cost.cpu_s = cpu_s_;
    m.cost.wall_s = wall_s_;
    m.cost.particles = s_.particles;
    m_.fill_meta(m);
    if (stopped)
      m.steady_state += "; stopped after " + std::to_string(blocks_done_) +
                        " blocks (stop_after_blocks), checkpoint " + opt_.checkpoint_path;
  }

  const cases::Case& c_;
  const RunOptions& opt_;
  const MethodSetup& s_;
  RunMethod& m_;
  LayerSampler sampler_;
  LayerProfiles out_;
  std::string kind_;
  int capacity_;  // blocks out_ holds: sampling.blocks, or max_blocks with a check
  Progress* prog_ = nullptr;
  double cpu0_ = 0;
  std::chrono::steady_clock::time_point wall0_, last_ck_, last_budget_check_;
  // Run state (checkpointed).
  Phase phase_ = Phase::warmup;
  int blocks_done_ = 0, tests_ = 0;
  bool have_prev_ = false;
  TestBlock prev_;
  double warmup_time_ = 0, block_duration_ = 0;
  double expected_blocks_ = 0;  // sampling blocks the run is expected to take (progress)
  int next_note_ = 0;           // the block count at which the check's note is shown next
  std::string stop_;            // why sampling ended (RunMeta::stop)
  double cpu_base_ = 0, wall_base_ = 0, cpu_s_ = 0, wall_s_ = 0;
  std::string steady_text_, last_verdict_ = "(none yet)";
};

}  // namespace

std::string_view segment_name(Segment s) {
  switch (s) {
    case Segment::warmup:
      return "warm-up";
    case Segment::test:
      return "steady?";
    case Segment::sample:
      return "sampling";
  }
  return "?";
}

MethodSetup method_setup(std::string name, const cases::Case& c, double sigma, std::int64_t N) {
  MethodSetup s;
  s.name = std::move(name);
  s.geometry = make_geometry(c.physics, sigma);
  s.particles = N;
  // Each simulated particle is one molecule: N of them fill n̄ h per unit of cross-section A.
  s.area = static_cast<double>(N) / (s.geometry.n_mean * s.geometry.h);
  s.start = std::make_shared<const InitialState>(s.geometry, c.sampling.start);
  return s;
}

LayerProfiles run_driver(const cases::Case& c, const RunOptions& opt, const MethodSetup& setup,
                         RunMethod& method) {
  if (opt.stop_after_blocks && *opt.stop_after_blocks < 1)
    throw std::invalid_argument("RunOptions::stop_after_blocks = " +
                                std::to_string(*opt.stop_after_blocks) + ", expected >= 1");
  if (opt.check && opt.max_blocks < c.sampling.blocks)
    throw std::invalid_argument(
        "RunOptions::max_blocks = " + std::to_string(opt.max_blocks) +
        ", expected >= sampling.blocks = " + std::to_string(c.sampling.blocks));
  if (!(opt.max_cpu_s >= 0))
    throw std::invalid_argument("RunOptions::max_cpu_s = " + format_g(opt.max_cpu_s) +
                                ", expected >= 0");
  if (!(opt.checkpoint_every_s >= 0))
    throw std::invalid_argument(
        "RunOptions::checkpoint_every_s = " + format_g(opt.checkpoint_every_s) + ", expected >= 0");
  // The case's own budget (sampling.max_cpu) unless the caller names one (--max-cpu).
  RunOptions o = opt;
  if (!(o.max_cpu_s > 0)) o.max_cpu_s = c.sampling.max_cpu;
  return Driver(c, o, setup, method).run();
}

}  // namespace granval::sim
