// Event-driven molecular dynamics (EDMD) of inelastic smooth hard spheres (d = 3) or disks
// (d = 2) between two thermal walls (SPEC §1, §6), and in a fully periodic box (homogeneous
// cooling). See sim/edmd/README.md for units, the wall choice, the estimators and the knobs.
//
// The engine (EdmdSystem) follows the classic scheme: cell lists, one predicted event per
// particle kept in a bucket calendar (Paul 2007; O(1) per event), local particle
// clocks (a particle is moved only when it takes part in an event or at a sampling time), and
// stale collisions recognised by the partner's collision counter. The loop reads as the
// algorithm: pop the earliest event, hand it to the handler of its kind.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

#include "granval/sim/initial_state.hpp"
#include "granval/sim/rng.hpp"
#include "granval/sim/sampler.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/sim/thermal_wall.hpp"
#include "granval/sim/vec.hpp"

namespace granval::sim {

enum class EdmdEventKind : std::uint8_t { collision, cell_crossing, wall, none };
std::string_view edmd_event_name(EdmdEventKind k);

struct EdmdConfig {
  int d = 3;
  double sigma = 1.0;  // diameter (internal units, λ̄)
  double alpha = 1.0;  // normal restitution (SPEC §1)
  // Box: x in [0, Lx), z in [0, Lz) periodic; y in [-Ly/2, Ly/2]: walls acting on particle
  // centres at y = ±Ly/2 when `walls`, periodic otherwise. d = 2: Lz is ignored (z = 0).
  double Lx = 1.0, Ly = 1.0, Lz = 1.0;
  bool walls = true;
  // Lees–Edwards shear (walls = false only): the periodic image above the box moves at
  // +shear along x relative to it, the one below at −shear (uniform shear flow, gradient
  // shear/Ly). 0: plain periodic.
  double shear = 0.0;
  ThermalWall wall_lo{1.0, 0.0, +1, 3, 1.0};  // at y = −Ly/2
  ThermalWall wall_hi{1.0, 0.0, -1, 3, 1.0};  // at y = +Ly/2
  // Cell lists: mean number of particles per cell the grid aims at (cells are never smaller
  // than σ and there are at least 3 per dimension; their shape follows the mean |v_a| of the
  // initial velocities). Chosen by measurement (bench_edmd).
  double cell_occupancy = 0.35;
  bool tc_model = false;  // TC model (Luding & McNamara): α → 1 if either partner collided
  double t_c = 0.0;       // less than t_c ago
};

// Event counters of one run (all since construction).
struct EdmdCounters {
  std::int64_t collisions = 0;  // executed binary collisions
  std::int64_t crossings = 0;   // cell crossings
  std::int64_t wall_hits = 0;
  std::int64_t stale = 0;           // popped collision events whose partner had changed
  std::int64_t tc_activations = 0;  // collisions made elastic by the TC model
  std::int64_t sorts = 0;           // memory reorderings (sort_particles)
  double energy_lost = 0.0;         // Σ energy dissipated in collisions (m = 1)
  std::int64_t events() const { return collisions + crossings + wall_hits + stale; }
};

// The complete dynamical state at a synchronisation instant (all particles at time `now`),
// for checkpoints. A system rebuilt from it with the same config and Rng state continues
// exactly as the original does after resync() (see EdmdSystem::resync).
struct EdmdState {
  double now = 0.0;
  std::vector<Vec3> r, v;
  std::vector<std::int64_t> count;  // per-particle collision counters
  std::array<int, 3> grid{};        // cells per axis
  std::vector<std::int64_t> cell;   // 3 logical cell coordinates per particle
  std::vector<double> t_last;       // last collision time (TC model)
  EdmdCounters counters;
};

class EdmdSystem {
 public:
  // Positions must lie in the box and not overlap (throws std::invalid_argument otherwise).
  EdmdSystem(const EdmdConfig& cfg, std::vector<Vec3> r, std::vector<Vec3> v, Rng* rng);
  // Rebuilds a system from state() of another with the same config (checkpoint resume).
  EdmdSystem(const EdmdConfig& cfg, const EdmdState& s, Rng* rng);

  EdmdState state() const;  // call right after resync()
  // Relabels the particles in cell order and predicts every event anew at time(): after it
  // the future depends only on state(), so a run resumed from state() is identical.
  void resync() { sort_particles(); }

  // Random non-overlapping positions (centres within the walls) with heights drawn from
  // `start`'s density, and Maxwellian velocities at its T(y) about its u_x(y) (a run's start).
  static void random_state(const EdmdConfig& cfg, std::int64_t N, const InitialState& start,
                           Rng& rng, std::vector<Vec3>& r, std::vector<Vec3>& v);
  // The same with uniform density, temperature T, u_x(y) linear from u_lo to u_hi (tests).
  static void random_state(const EdmdConfig& cfg, std::int64_t N, double T, double u_lo,
                           double u_hi, Rng& rng, std::vector<Vec3>& r, std::vector<Vec3>& v);

  // Executes every event earlier than t, then moves all particles to time t (a sampling
  // instant: positions() and velocities() are then current).
  void run_until(double t);
  double time() const { return now_; }

  // Collision hooks for sampling: add_collision and add_collisional (lab-frame energy, see
  // sampler.hpp) at every executed collision. nullptr = off.
  void set_sampler(LayerSampler* s) { sampler_ = s; }

  std::size_t size() const { return p_.size(); }
  const Vec3& position(std::size_t i) const { return p_[i].r; }  // valid after run_until
  const Vec3& velocity(std::size_t i) const { return p_[i].v; }
  const EdmdCounters& counters() const { return cnt_; }
  WallTally& tally_lo() { return tally_lo_; }
  WallTally& tally_hi() { return tally_hi_; }
  const EdmdConfig& config() const { return cfg_; }
  std::array<int, 3> cells() const { return {nc_[0], nc_[1], nc_[2]}; }

  double kinetic_energy() const;  // Σ m v²/2 (m = 1)
  Vec3 momentum() const;
  // Largest overlap σ − |r_ij| over all pairs (≤ 0 when none), by cell lists; call after
  // run_until. Used by tests and debug checks.
  double max_overlap() const;
  std::size_t bytes() const;  // memory held by the engine

 private:
  // Hot data, one 64-byte cache line per particle: what a pair test and a flight need.
  struct alignas(64) Particle {
    Vec3 r;          // position at the local time t
    double t = 0.0;  // local clock
    Vec3 v;
    std::uint32_t count = 0;  // trajectory changes (collisions, wall hits)
    int next = -1;            // next particle in the same cell
  };
  // Cold data, touched only by the particle's own events.
  struct Cold {
    int c[3] = {0, 0, 0};                                      // cell coordinates
    double t_last = -std::numeric_limits<double>::infinity();  // last collision (TC model)
  };
  // An event in 16 bytes. code ≥ 0: collision with particle `code` (whose collision counter
  // was partner_count); −1 − (2·axis + (dir > 0)): cell crossing; −7 − (upper wall): wall.
  static constexpr int kNoEvent = std::numeric_limits<int>::min();
  static constexpr int crossing_code(int axis, int up) { return -1 - (2 * axis + up); }
  static constexpr int wall_code(int up) { return -7 - up; }
  struct Event {
    double t = std::numeric_limits<double>::infinity();
    int code = kNoEvent;
    std::uint32_t partner_count = 0;
    EdmdEventKind kind() const {
      return code >= 0                     ? EdmdEventKind::collision
             : code >= crossing_code(2, 1) ? EdmdEventKind::cell_crossing
             : code >= wall_code(1)        ? EdmdEventKind::wall
                                           : EdmdEventKind::none;
    }
  };
  // What the event loop touches of a particle besides Particle, in one cache line.
  struct alignas(64) Sched {
    Event ev;                            // the scheduled event
    Event cand;                          // best collision found by the last scan
    double t_face[3] = {0.0, 0.0, 0.0};  // when the current flight reaches the next cell face
    int ov_pos = -1;                     // index in the calendar's overflow array
  };

  // Handlers, one per event kind.
  void on_collision(int i);
  void on_cell_crossing(int i);
  void on_wall(int i);

  // Relabels the particles in cell order (so that neighbours are neighbours in memory) and
  // predicts every event anew, at now_. Done at construction and at resync().
  void sort_particles();  // relabel(), then predict_all()
  void relabel();         // the particles (and cell lists) in cell order, all moved to now_
  void predict_all();     // every particle's events anew, and the calendar
  // Checks cfg_, sizes the cell grid (shaped by the velocities v, or as given by nc) and the
  // arrays.
  void init_grid(std::size_t N, const std::vector<Vec3>* v, const int* nc);
  void predict_full(int i) {  // new flight (or stale candidate): scan all neighbour cells
    scan_full(i);
    face_times(i);
    schedule(i);
  }
  void scan_full(int i);   // s_[i].cand = best collision with all 3^d neighbour cells
  void face_times(int i);  // s_[i].t_face of the current flight
  void predict_after_crossing(int i, int axis, int dir);
  void scan_layer(int i, int axis, int base, double shift);  // s_[i].cand vs the new layer
  // Neighbours of cell coordinate c along one axis, offsets −1, 0, +1 in slots 0..2: the
  // cell-index contribution (coordinate × stride, kNoCell if there is no such cell) and the
  // periodic image shift. Tabulated per axis and coordinate (init_grid).
  static constexpr int kNoCell = -(1 << 29);
  struct AxisNeighbours {
    int idx[3];
    double shift[3];
  };
  void init_neighbours();
  // Best collision of i (at ri with vi at now_) with the particles of one cell, seen through
  // the periodic image shift s.
  void scan_cell(int i, int cell, const Vec3& ri, const Vec3& vi, const Vec3& s, Event& best) const;
  void schedule(int i);    // re-queues i at next_event
  void next_event(int i);  // s_[i].ev = min(cached collision, crossing/wall)
  // Earliest contact time ≥ now_ of i (at ri with vi at now_) and j, or +inf; dr uses the
  // image of j shifted by s.
  double pair_time(const Vec3& ri, const Vec3& vi, int j, const Vec3& s) const;
  // Minimum image of a separation r_j − r_i; with a Lees–Edwards shear, *dvx (if given)
  // receives the x velocity of j's image relative to j (±shear across the seam, else 0).
  Vec3 min_image(Vec3 dr, double* dvx = nullptr) const;
  // Lees–Edwards (cfg_.shear ≠ 0). The images across the y seam slide along x, so which cells
  // there neighbour a particle changes without any event of its own. Time is cut into
  // epochs, during which the shear displaces the images by less than one cell width w_x:
  // epoch k ends at le_time(k + 1) = (k + 1) w_x/|shear|. A seam-row particle (bottom or top
  // row of cells) scans across the seam the 5 cells along x that its images can reach within
  // the epoch, and at each epoch's end every seam-row particle is predicted afresh (on_shift).
  bool lees_edwards() const { return cfg_.shear != 0.0; }
  double le_time(std::int64_t k) const {
    return static_cast<double>(k) * w_[0] / std::abs(cfg_.shear);
  }
  double le_offset() const;  // x displacement of the image above, shear·now_ mod Lx, in [0, Lx)
  bool seam_row(int i) const { return cold_[i].c[1] == 0 || cold_[i].c[1] == nc_[1] - 1; }
  void on_shift();  // end of a Lees–Edwards epoch
  // The cells across the seam (image n = ±1 above/below) that particle i's images can reach
  // within the epoch: scanned into best.
  void scan_seam(int i, int n, int cy, const Vec3& ri, const Vec3& vi, Event& best) const;
  void advance(int i, double t) {
    Particle& q = p_[i];
    q.r += q.v * (t - q.t);
    q.t = t;
  }
  int cell_of(int i) const { return cell_index(cold_[i].c); }
  // A neighbour's cell index, or the always-empty list when there is no such cell (a summed
  // index < 0), chosen without a branch.
  int live_cell(int cell) const { return cell >= 0 ? cell : empty_cell_; }
  int cell_index(const int c[3]) const { return (c[0] * nc_[1] + c[1]) * nc_[2] + c[2]; }
  void cell_insert(int i);
  void cell_remove(int i);

  // Event calendar (bucket queue after Paul 2007, J. Comput. Phys. 221, 615): the window
  // [t0_, t0_ + nb_·bw) is cut into nb_ buckets of width bw; a bucket is an unsorted singly
  // linked list of particles; only the current bucket's events are ordered, in a small sorted
  // array (cur_). Events beyond the window wait unsorted in the overflow array (a new window
  // sweeps it, rather than chasing links through the particles' records); when the window is
  // exhausted a new one starts at the earliest pending event (q_new_window). O(1) per event. Window
  // = kWindow × (time by which half the pending events fall due, set by q_reset at every resync),
  // kBucketsPerEvent·N buckets: within 1% of the fewest instructions over kWindow 1–8 × 0.5–2
  // buckets per particle (callgrind, φ = 0.007, bench/RESULTS.md).
  static constexpr double kWindow = 4.0, kBucketsPerEvent = 1.0;
  // Where an event of time t is: bucket floor((t − t0_)/bw) if < nb_ (in cur_ if it is
  // ≤ cur_bucket_), else the overflow array. Fixed between q_reset/q_new_window, so a queued
  // event's place follows from its time alone.
  double q_slot(double t) const { return (t - t0_) * inv_bw_; }
  void q_reset();       // rebuilds the calendar from the events of all particles (bucket width)
  void q_new_window();  // starts a window at the earliest pending event (all in the overflow)
  void q_insert(int i);
  void q_push_overflow(int i);
  void q_remove(int i);            // call before s_[i].ev changes
  int q_top();                     // particle with the earliest event, or -1 when none is finite
  void cur_push(double t, int i);  // into the current bucket, kept sorted

  EdmdConfig cfg_;
  Rng* rng_;
  LayerSampler* sampler_ = nullptr;
  double now_ = 0.0;
  double L_[3];
  int nc_[3];
  int stride_[3];  // cell-index strides of the three axes
  std::vector<AxisNeighbours> nbr_[3];
  double w_[3];   // cell widths
  double lo_[3];  // box lower corner
  std::vector<Particle> p_;
  std::vector<Cold> cold_;
  std::vector<Sched> s_;
  std::vector<int> head_;  // first particle of each cell, and of the empty list empty_cell_
  int empty_cell_ = 0;
  struct Pending {
    double t;
    int id;
  };
  std::vector<int> bucket_;      // first particle of each bucket
  std::vector<int> qnext_;       // the next particle in the same bucket (apart from the records:
                                 // 4 bytes per particle, walked ahead of the events)
  std::vector<Pending> cur_;     // the current bucket, latest first
  std::vector<double> scratch_;  // q_reset's work array
  std::vector<int> ov_;          // the overflow: particles whose events are beyond the window
  int cur_bucket_ = 0, nb_ = 0;
  double t0_ = 0.0, inv_bw_ = 1.0;
  EdmdCounters cnt_;
  std::int64_t le_epoch_ =
      0;  // Lees–Edwards epochs completed (their ends le_time(k ≤ le_epoch_) passed)
  WallTally tally_lo_, tally_hi_;
};

// The `edmd` simulator: Case → LayerProfiles (SPEC §6 sampling through the shared
// LayerSampler; wall fluxes from the ThermalWall tallies).
class EdmdSimulator : public Simulator {
 public:
  std::string_view name() const override { return "edmd"; }
  LayerProfiles run(const cases::Case& c, const RunOptions& opt) override;

  // Knob not in the case file (performance only, no effect on physics).
  double cell_occupancy = 0.35;
};

std::unique_ptr<Simulator> make_edmd();

}  // namespace granval::sim
