// The trade study (tradeoff.hpp).
#include "granval/validation/tradeoff.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unistd.h>

#include "granval/cases/load.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/measurement.hpp"
#include "granval/validation/parallel.hpp"
#include "granval/validation/trade_model.hpp"
#include "granval/version.hpp"

namespace granval::validation {

using cases::Method;
using cases::Quantity;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string method_key(Method m) {
  return std::string(cases::name(m));
}

std::vector<double> sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

TradeKnob knob(std::string key, std::vector<double> values, double ref, bool inverse,
               std::string x_name, int order) {
  values.push_back(ref);
  return {std::move(key), sorted(std::move(values)), ref, inverse, std::move(x_name), order};
}

// Weighted least squares y = v0 + c t (t = x^p): v0, c, their errors and χ².
struct Line {
  double v0 = kNaN, c = kNaN, v0_err = kNaN, c_err = kNaN, chi2 = kNaN;
};
Line fit_line(const std::vector<double>& t, const std::vector<double>& y,
              const std::vector<double>& e) {
  double S = 0, St = 0, Stt = 0, Sy = 0, Sty = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double w = 1.0 / (e[i] * e[i]);
    S += w, St += w * t[i], Stt += w * t[i] * t[i], Sy += w * y[i], Sty += w * t[i] * y[i];
  }
  const double D = S * Stt - St * St;
  Line L;
  if (!(D > 0)) return L;
  L.c = (S * Sty - St * Sy) / D;
  L.v0 = (Stt * Sy - St * Sty) / D;
  L.c_err = std::sqrt(S / D);
  L.v0_err = std::sqrt(Stt / D);
  L.chi2 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = (y[i] - L.v0 - L.c * t[i]) / e[i];
    L.chi2 += r * r;
  }
  return L;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }),
          v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string num(double x, int digits = 4) {
  return std::isfinite(x) ? fmt::format("{:.{}g}", x, digits) : "—";
}

// The points of one knob's fit: the reference and the points that vary it.
std::vector<std::size_t> knob_points(const TradeStudy& s, int k) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    if ((s.points[i].varied == -1 || s.points[i].varied == k) && s.points[i].runs > 0)
      out.push_back(i);
  return out;
}

double total_error(const TradeStudy& s, Quantity q, const TradePoint& p) {
  const auto it = p.q.find(q);
  if (it == p.q.end()) return kNaN;
  const double b = s.bias(q, p);
  return std::hypot(it->second.err, std::isfinite(b) ? b : 0.0);
}

}  // namespace

const std::vector<Quantity>& trade_quantities() {
  // The measured quantities, and the exact balances every walls run is judged on (their noise
  // and 1/N bias plan the runs of accuracy = "rules"; the release sweeps' sampling is set by
  // Pyy_uniform's).
  static const std::vector<Quantity> q = {
      Quantity::a,      Quantity::gamma, Quantity::Phi,         Quantity::eta,
      Quantity::theta_x, Quantity::theta_y, Quantity::lambda,  Quantity::phi,
      Quantity::Pyy_uniform, Quantity::p_uniform};
  return q;
}

std::vector<TradeKnob> default_knobs(Method m, const cases::Case& c, std::int64_t N) {
  const std::string mk = method_key(m);
  std::vector<TradeKnob> k;
  const double n = static_cast<double>(N);
  const auto N_knob = [&] {
    return knob(mk + ".N", {std::round(n / 4), std::round(n / 2)}, n, true, "1/N", 1);
  };
  switch (m) {
    case Method::dsmc: {
      const double dt = c.dsmc.dt_per_tcoll, cx = c.dsmc.cells_per_mfp;
      // dt_per_tcoll <= 1 (the case loader's range).
      k.push_back(knob("dsmc.dt_per_tcoll", {dt / 4, dt / 2, std::min(1.0, dt * 2)}, dt, false,
                       "dt/t_coll", 2));
      k.push_back(knob("dsmc.cells_per_mfp", {cx / 2, cx * 2}, cx, true, "dx/lambda", 2));
      k.push_back(N_knob());
      break;
    }
    case Method::edmd: {
      const double phi = c.physics.solid_fraction;
      k.push_back(knob("physics.solid_fraction", {phi * 4, phi * 16}, phi, false, "phi", 1));
      k.push_back(N_knob());
      break;
    }
    case Method::lammps: {
      const double tc = sim::lammps_contact_time(c);
      k.push_back(knob("lammps.contact_time", {tc / 2, tc * 2}, tc, false, "t_c", 1));
      k.push_back(N_knob());
      break;
    }
  }
  return k;
}

TradeKnob parse_knob(const std::string& spec, Method m, const cases::Case& c, std::int64_t N) {
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--vary " + spec + ": expected key=v1,v2,…");
  const std::string key = spec.substr(0, eq);
  std::vector<double> values;
  std::stringstream in(spec.substr(eq + 1));
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    double v = kNaN;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
    }
    if (used != item.size() || !std::isfinite(v) || v <= 0)
      throw std::invalid_argument("--vary " + spec + ": '" + item + "' is not a positive number");
    values.push_back(v);
  }
  if (values.empty()) throw std::invalid_argument("--vary " + spec + ": no values");
  for (TradeKnob k : default_knobs(m, c, N))
    if (k.key == key) {
      k.values = sorted(values);
      k.values.push_back(k.ref);
      k.values = sorted(k.values);
      return k;
    }
  throw std::invalid_argument("--vary " + spec + ": " + key + " is not a knob of " +
                              method_key(m) + " (its knobs: see granval tradeoff --help)");
}

double TradeStudy::bias(Quantity q, const TradePoint& p) const {
  const auto it = fits.find(q);
  if (it == fits.end()) return kNaN;
  double b = 0;
  for (std::size_t k = 0; k < knobs.size(); ++k) {
    const BiasFit& f = it->second[k];
    if (!std::isfinite(f.c)) return kNaN;
    b += f.c * std::pow(knobs[k].x(p.knob[k]), f.power);
  }
  return b;
}

TradeStudy run_tradeoff(const TradeOptions& o) {
  const cases::Case base = cases::load_case(o.case_path, o.settings);
  TradeStudy s;
  s.case_name = base.name;
  s.method = method_key(o.method);
  s.alpha = base.physics.alpha;
  s.collision_rate = collision_rate(base);
  s.N_ref = o.N_ref > 0 ? o.N_ref : cases::particles(base, o.method);
  s.seeds = o.seeds;
  for (const std::string& x : o.settings) s.settings_text += (s.settings_text.empty() ? "" : " ") + x;
  s.knobs = o.knobs.empty() ? default_knobs(o.method, base, s.N_ref) : o.knobs;
  // The reference point, then one knob at a time.
  const auto make_point = [&](int varied, double value) {
    TradePoint p;
    p.varied = varied;
    for (std::size_t k = 0; k < s.knobs.size(); ++k) {
      const double v = static_cast<int>(k) == varied ? value : s.knobs[k].ref;
      p.knob.push_back(v);
      p.settings.push_back(s.knobs[k].key + "=" + fmt::format("{:.17g}", v));
    }
    if (std::none_of(s.knobs.begin(), s.knobs.end(),
                     [&](const TradeKnob& k) { return k.key == s.method + ".N"; }))
      p.settings.push_back(s.method + ".N=" + std::to_string(s.N_ref));
    return p;
  };
  s.points.push_back(make_point(-1, 0));
  for (std::size_t k = 0; k < s.knobs.size(); ++k)
    for (double v : s.knobs[k].values)
      if (v != s.knobs[k].ref) s.points.push_back(make_point(static_cast<int>(k), v));
  // Every point's case is checked before any run (a bad knob value is bad input).
  std::vector<cases::Case> point_case;
  for (const TradePoint& p : s.points) {
    std::vector<std::string> all = o.settings;
    all.insert(all.end(), p.settings.begin(), p.settings.end());
    point_case.push_back(cases::load_case(o.case_path, all));
  }
  struct Job {
    std::size_t point;
    int seed;
  };
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    for (int seed = 1; seed <= o.seeds; ++seed) jobs.push_back({i, seed});
  std::vector<std::optional<Measurement>> measured(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::vector<double> cpu(jobs.size(), 0.0), ptime(jobs.size(), 0.0), stime(jobs.size(), 0.0);
  std::mutex io;
  std::size_t done = 0;
  parallel_for(jobs.size(), o.jobs, [&](std::size_t j) {
    const cases::Case& c = point_case[jobs[j].point];
    try {
      sim::RunOptions ro;
      ro.seed = static_cast<std::uint64_t>(jobs[j].seed);
      ro.progress = false;
      const sim::LayerProfiles prof = sim::make_simulator(s.method)->run(c, ro);
      Measurement m = measure_run(prof);
      if (!m.measured) throw std::runtime_error(m.measure_error);
      cpu[j] = prof.meta.cost.cpu_s;
      const double N = static_cast<double>(prof.meta.particles);
      stime[j] = N * m.measured->sampled_time;
      ptime[j] = N * (m.measured->warmup_time + m.measured->sampled_time);
      measured[j] = std::move(m);
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
    std::lock_guard<std::mutex> l(io);
    ++done;
    if (o.progress) {
      const TradePoint& p = s.points[jobs[j].point];
      std::string what;
      for (const std::string& x : p.settings) what += " " + x;
      std::fprintf(stderr, "[%zu/%zu] point %zu seed %d:%s: %s\n", done, jobs.size(),
                   jobs[j].point, jobs[j].seed, what.c_str(),
                   errors[j].empty() ? fmt::format("{:.1f} CPU-s", cpu[j]).c_str()
                                     : errors[j].c_str());
    }
  });
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    TradePoint& p = s.points[jobs[j].point];
    if (!measured[j]) {
      if (p.error.empty()) p.error = errors[j];
      continue;
    }
    ++p.runs;
    p.cpu_s += cpu[j];
    p.particle_time += ptime[j];
    p.sampled_particle_time += stime[j];
  }
  // Inverse-variance mean over the seeds (plain mean where errors are not finite).
  for (std::size_t i = 0; i < s.points.size(); ++i)
    for (Quantity q : trade_quantities()) {
      double sw = 0, swv = 0, sv = 0;
      int n = 0;
      bool weighted = true;
      for (std::size_t j = 0; j < jobs.size(); ++j) {
        if (jobs[j].point != i || !measured[j]) continue;
        const std::optional<Value> got = value_of(*measured[j], q);
        if (!got || !std::isfinite(got->value)) continue;
        const Value v = *got;
        ++n, sv += v.value;
        if (std::isfinite(v.err) && v.err > 0)
          sw += 1 / (v.err * v.err), swv += v.value / (v.err * v.err);
        else
          weighted = false;
      }
      if (n == 0) continue;
      s.points[i].q[q] = weighted ? Value{swv / sw, 1 / std::sqrt(sw)} : Value{sv / n, kNaN};
    }
  analyse(s);
  return s;
}

void analyse(TradeStudy& s) {
  s.fits.clear(), s.extrapolated.clear(), s.noise.clear(), s.cost_power.clear();
  const TradePoint* ref = nullptr;
  for (const TradePoint& p : s.points)
    if (p.varied == -1 && p.runs > 0) ref = &p;
  for (Quantity q : trade_quantities()) {
    std::vector<BiasFit>& fits = s.fits[q];
    for (std::size_t k = 0; k < s.knobs.size(); ++k) {
      std::vector<double> x, y, e;
      for (std::size_t i : knob_points(s, static_cast<int>(k))) {
        const auto it = s.points[i].q.find(q);
        if (it == s.points[i].q.end() || !(it->second.err > 0)) continue;
        x.push_back(s.knobs[k].x(s.points[i].knob[k]));
        y.push_back(it->second.value);
        e.push_back(it->second.err);
      }
      BiasFit f;
      f.points = static_cast<int>(x.size());
      if (x.size() >= 2) {
        Line fit[3];
        for (int p : {1, 2}) {
          std::vector<double> t(x.size());
          for (std::size_t i = 0; i < x.size(); ++i) t[i] = std::pow(x[i], p);
          fit[p] = fit_line(t, y, e);
        }
        const double dof = std::max(1.0, static_cast<double>(x.size()) - 2);
        // The expected order (2 for DSMC's Δt and Δx, 1 for 1/N, φ and t_c) unless the other
        // fits better by Δχ² > 4 (the data show another order at 2σ).
        const int expected = s.knobs[k].order;
        const int p = fit[3 - expected].chi2 < fit[expected].chi2 - 4.0 ? 3 - expected : expected;
        f.power = p;
        f.c = fit[p].c, f.c_err = fit[p].c_err, f.v0 = fit[p].v0, f.v0_err = fit[p].v0_err;
        f.chi2_dof = fit[p].chi2 / dof, f.chi2_dof_other = fit[3 - p].chi2 / dof;
      } else {
        f.c = kNaN;
      }
      fits.push_back(f);
    }
    // Extrapolated: the reference value less every knob's modelled bias at the reference.
    if (ref && ref->q.count(q)) {
      const Value r = ref->q.at(q);
      double v = r.value, var = r.err * r.err;
      for (std::size_t k = 0; k < s.knobs.size(); ++k) {
        const BiasFit& f = fits[k];
        if (!std::isfinite(f.c)) continue;
        const double t = std::pow(s.knobs[k].x(s.knobs[k].ref), f.power);
        v -= f.c * t;
        var += f.c_err * t * f.c_err * t;
      }
      s.extrapolated[q] = {v, std::sqrt(var)};
    }
    std::vector<double> noise;
    for (const TradePoint& p : s.points)
      if (p.runs > 0 && p.q.count(q))
        noise.push_back(p.q.at(q).err * std::sqrt(p.sampled_particle_time));
    s.noise[q] = median(noise);
  }
  // Cost: CPU-s per particle per unit time; its power in each knob from a log-log fit.
  if (ref && ref->particle_time > 0) s.cost_rate = ref->cpu_s / ref->particle_time;
  for (std::size_t k = 0; k < s.knobs.size(); ++k) {
    std::vector<double> lx, ly, e;
    for (std::size_t i : knob_points(s, static_cast<int>(k)))
      if (s.points[i].particle_time > 0 && s.points[i].cpu_s > 0) {
        lx.push_back(std::log(s.points[i].knob[k]));
        ly.push_back(std::log(s.points[i].cpu_s / s.points[i].particle_time));
        e.push_back(1.0);
      }
    s.cost_power.push_back(lx.size() >= 2 ? fit_line(lx, ly, e).c : kNaN);
  }
}

std::vector<std::size_t> pareto_front(const TradeStudy& s, Quantity q) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    if (s.points[i].runs > 0 && std::isfinite(total_error(s, q, s.points[i]))) idx.push_back(i);
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t a, std::size_t b) { return s.points[a].cpu_s < s.points[b].cpu_s; });
  std::vector<std::size_t> front;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i : idx) {
    const double e = total_error(s, q, s.points[i]);
    if (e < best) front.push_back(i), best = e;
  }
  return front;
}

std::string trade_report(const TradeStudy& s, Quantity pq) {
  std::string o = fmt::format("# Trade study: {} with {} (N_ref = {}, {} seeds per point{})\n\n",
                              s.case_name, s.method, s.N_ref, s.seeds,
                              s.settings_text.empty() ? "" : ", --set " + s.settings_text);
  o += "Points (one knob off its reference at a time; value ± 1σ, seeds pooled):\n\n| # |";
  for (const TradeKnob& k : s.knobs) o += " " + k.key + " |";
  o += " CPU-s |";
  for (Quantity q : trade_quantities()) o += fmt::format(" {} |", cases::name(q));
  o += "\n|---|";
  for (std::size_t i = 0; i < s.knobs.size() + 1 + trade_quantities().size(); ++i) o += "---|";
  o += "\n";
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const TradePoint& p = s.points[i];
    o += fmt::format("| {}{} |", i, p.varied == -1 ? " (ref)" : "");
    for (double v : p.knob) o += fmt::format(" {} |", num(v));
    o += fmt::format(" {} |", num(p.cpu_s, 3));
    for (Quantity q : trade_quantities()) {
      const auto it = p.q.find(q);
      o += it == p.q.end() ? " — |"
                           : fmt::format(" {} ± {} |", num(it->second.value, 5),
                                         num(it->second.err, 2));
    }
    if (!p.error.empty()) o += " " + p.error;
    o += "\n";
  }
  o += "\nBias fits v = v0 + c x^p per knob (others at the reference); extrapolated = reference "
       "value − Σ c x_ref^p:\n\n| quantity | extrapolated |";
  for (const TradeKnob& k : s.knobs) o += fmt::format(" {} (x = {}): c, p, χ²/dof (other p) |", k.key, k.x_name);
  o += " bias at ref | noise σ·sqrt(N T) |\n|---|---|";
  for (std::size_t k = 0; k < s.knobs.size(); ++k) o += "---|";
  o += "---|---|\n";
  const TradePoint* ref = s.points.empty() ? nullptr : &s.points.front();
  for (Quantity q : trade_quantities()) {
    const auto ex = s.extrapolated.find(q);
    o += fmt::format("| {} | {} |", cases::name(q),
                     ex == s.extrapolated.end()
                         ? "—"
                         : num(ex->second.value, 5) + " ± " + num(ex->second.err, 2));
    for (const BiasFit& f : s.fits.at(q))
      o += std::isfinite(f.c) ? fmt::format(" {} ± {}, {}, {} ({}) |", num(f.c, 3),
                                            num(f.c_err, 2), f.power, num(f.chi2_dof, 2),
                                            num(f.chi2_dof_other, 2))
                              : " — |";
    o += fmt::format(" {} | {} |\n", ref ? num(s.bias(q, *ref), 2) : "—", num(s.noise.at(q), 3));
  }
  o += fmt::format("\nCost at the reference: {} CPU-s per particle per unit time; power of the "
                   "cost in each knob:",
                   num(s.cost_rate, 3));
  for (std::size_t k = 0; k < s.knobs.size(); ++k)
    o += fmt::format(" {} {}", s.knobs[k].key, num(s.cost_power[k], 2));
  o += ".\n";
  // The elastic literature (issue 12): η/η0 = 1 + (16/45π) Δx² (Alexander, Garcia & Alder
  // 1998) and 1 + (16/75π) Δt² (Hadjiconstantinou 2000), Δx in mean free paths, Δt in mean
  // collision times.
  const auto eta_fits = s.fits.find(Quantity::eta);
  const auto eta_ex = s.extrapolated.find(Quantity::eta);
  if (eta_fits != s.fits.end() && eta_ex != s.extrapolated.end() && s.method == "dsmc") {
    o += fmt::format("\nViscosity against the elastic literature (α = {}{}): relative "
                     "coefficient c/η0 of η = η0 (1 + (c/η0) x^2):\n\n",
                     num(s.alpha), s.alpha == 1.0 ? "" : ", inelastic: the elastic values are "
                                                         "the comparison, not the expectation");
    for (std::size_t k = 0; k < s.knobs.size(); ++k) {
      const double lit = s.knobs[k].x_name == "dx/lambda"   ? 16.0 / (45.0 * std::numbers::pi)
                         : s.knobs[k].x_name == "dt/t_coll" ? 16.0 / (75.0 * std::numbers::pi)
                                                            : kNaN;
      if (!std::isfinite(lit)) continue;
      // The quadratic fit, whatever power won: the literature's form.
      std::vector<double> t, y, e;
      for (std::size_t i : knob_points(s, static_cast<int>(k))) {
        const auto it = s.points[i].q.find(Quantity::eta);
        if (it == s.points[i].q.end()) continue;
        t.push_back(std::pow(s.knobs[k].x(s.points[i].knob[k]), 2));
        y.push_back(it->second.value);
        e.push_back(it->second.err);
      }
      const Line L = fit_line(t, y, e);
      o += fmt::format("- {}: measured {} ± {}, literature {} ({})\n", s.knobs[k].key,
                       num(L.c / L.v0, 3), num(L.c_err / L.v0, 2), num(lit, 3),
                       s.knobs[k].x_name == "dx/lambda" ? "Alexander, Garcia & Alder 1998"
                                                        : "Hadjiconstantinou 2000");
    }
  }
  o += fmt::format("\nPareto front of {} (total error sqrt(σ² + bias²) against CPU):\n\n"
                   "| point | CPU-s | σ | modelled bias | total |\n|---|---|---|---|---|\n",
                   cases::name(pq));
  for (std::size_t i : pareto_front(s, pq)) {
    const TradePoint& p = s.points[i];
    o += fmt::format("| {} | {} | {} | {} | {} |\n", i, num(p.cpu_s, 3), num(p.q.at(pq).err, 2),
                     num(s.bias(pq, p), 2), num(total_error(s, pq, p), 2));
  }
  return o;
}

std::string trade_points_tsv(const TradeStudy& s) {
  std::string o = "point\tvaried";
  for (const TradeKnob& k : s.knobs) o += "\t" + k.key;
  o += "\truns\tcpu_s\tparticle_time";
  for (Quantity q : trade_quantities()) {
    const std::string n(cases::name(q));
    o += "\t" + n + "\t" + n + "_err\t" + n + "_bias";
  }
  o += "\n";
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const TradePoint& p = s.points[i];
    o += fmt::format("{}\t{}", i, p.varied == -1 ? "ref" : s.knobs[p.varied].key);
    for (double v : p.knob) o += fmt::format("\t{:.6g}", v);
    o += fmt::format("\t{}\t{:.4g}\t{:.6g}", p.runs, p.cpu_s, p.particle_time);
    for (Quantity q : trade_quantities()) {
      const auto it = p.q.find(q);
      o += it == p.q.end() ? "\tnan\tnan\tnan"
                           : fmt::format("\t{:.8g}\t{:.3g}\t{:.3g}", it->second.value,
                                         it->second.err, s.bias(q, p));
    }
    o += "\n";
  }
  return o;
}

// "<host>, <cores> cores, load <1-min load average> when written" (CPU figures depend on it).
std::string machine_text() {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  double load = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return fmt::format("{}, {} cores, load {:.2f} when written", host,
                     std::thread::hardware_concurrency(), load);
}

std::string trade_model_toml(const TradeStudy& s, const std::string& command) {
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::string o = fmt::format(
      "# Trade model of {} (validation/README.md, \"Trade models\"), written by granval tradeoff.\n"
      "# bias of a quantity = sum over knobs of c * x^power (x = value, or 1/value when\n"
      "# inverse); noise: sigma = noise / sqrt(N * sampled time * r); cost = cost_rate * N * time *\n"
      "# prod (value/ref)^cost_power (* r for dsmc and edmd), r = collision rate of the case /\n"
      "# collision_rate (validation::collision_rate).\n"
      "method = \"{}\"\ncase = \"{}\"\ncommand = \"{}\"\ncommit = \"{}\"\ndate = \"{}\"\n"
      "machine = \"{}\"\nseeds = {}\nN_ref = {}\n"
      "cost_rate = {:.4g}  # CPU-s per particle per unit time\n"
      "collision_rate = {:.6g}  # of the case's steady state, sqrt(T-/m)/mean free path\n",
      s.method, s.method, s.case_name, command, git_commit(), date, machine_text(), s.seeds,
      s.N_ref, s.cost_rate, s.collision_rate);
  for (std::size_t k = 0; k < s.knobs.size(); ++k) {
    const TradeKnob& kn = s.knobs[k];
    o += fmt::format("\n[[knobs]]\nkey = \"{}\"\nx = \"{}\"\ninverse = {}\nref = {:.6g}\n"
                     "min = {:.6g}\nmax = {:.6g}\ncost_power = {:.3g}\n",
                     kn.key, kn.x_name, kn.inverse ? "true" : "false", kn.ref, kn.values.front(),
                     kn.values.back(), std::isfinite(s.cost_power[k]) ? s.cost_power[k] : 0.0);
  }
  for (Quantity q : trade_quantities()) {
    const auto ex = s.extrapolated.find(q);
    o += fmt::format("\n[[quantities]]\nname = \"{}\"\nnoise = {:.4g}\n", cases::name(q),
                     s.noise.at(q));
    if (ex != s.extrapolated.end())
      o += fmt::format("extrapolated = {:.6g}\nextrapolated_err = {:.3g}\n", ex->second.value,
                       ex->second.err);
    for (std::size_t k = 0; k < s.knobs.size(); ++k) {
      const BiasFit& f = s.fits.at(q)[k];
      if (!std::isfinite(f.c)) continue;
      o += fmt::format("[[quantities.bias]]\nknob = \"{}\"\npower = {}\nc = {:.4g}\nerr = {:.3g}\n"
                       "chi2_dof = {:.3g}\n",
                       s.knobs[k].key, f.power, f.c, f.c_err, f.chi2_dof);
    }
  }
  return o;
}

std::string trade_svg(const TradeStudy& s, Quantity q) {
  // Log-log axes over the points' CPU and total error; the front joined by a line.
  std::vector<std::size_t> pts;
  double x0 = 1e300, x1 = 0, y0 = 1e300, y1 = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double e = total_error(s, q, s.points[i]), c = s.points[i].cpu_s;
    if (!(e > 0) || !(c > 0)) continue;
    pts.push_back(i);
    x0 = std::min(x0, c), x1 = std::max(x1, c), y0 = std::min(y0, e), y1 = std::max(y1, e);
  }
  const double W = 640, H = 440, L = 80, R = 20, T = 30, B = 60;
  const double lx0 = std::log10(x0) - 0.1, lx1 = std::log10(std::max(x1, x0 * 1.01)) + 0.1;
  const double ly0 = std::log10(y0) - 0.1, ly1 = std::log10(std::max(y1, y0 * 1.01)) + 0.1;
  const auto X = [&](double c) { return L + (std::log10(c) - lx0) / (lx1 - lx0) * (W - L - R); };
  const auto Y = [&](double e) { return H - B - (std::log10(e) - ly0) / (ly1 - ly0) * (H - T - B); };
  std::string o = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n<text x=\"{}\" y=\"18\">{} with {}: total error of {} against CPU "
      "(log-log; Pareto front joined)</text>\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" "
      "fill=\"none\" stroke=\"black\"/>\n",
      W, H, L, s.case_name, s.method, cases::name(q), L, T, W - L - R, H - T - B);
  for (int d = static_cast<int>(std::ceil(lx0)); d <= static_cast<int>(std::floor(lx1)); ++d)
    o += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">1e{}</text>\n",
                     X(std::pow(10.0, d)), H - B + 16, d);
  for (int d = static_cast<int>(std::ceil(ly0)); d <= static_cast<int>(std::floor(ly1)); ++d)
    o += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">1e{}</text>\n", L - 6,
                     Y(std::pow(10.0, d)) + 4, d);
  o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">CPU seconds (all seeds)</text>\n"
                   "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" "
                   "text-anchor=\"middle\">sqrt(sigma² + bias²) of {}</text>\n",
                   (L + W - R) / 2, H - 20, (T + H - B) / 2, (T + H - B) / 2, cases::name(q));
  std::string line;
  for (std::size_t i : pareto_front(s, q))
    line += fmt::format("{:.1f},{:.1f} ", X(s.points[i].cpu_s), Y(total_error(s, q, s.points[i])));
  o += "<polyline fill=\"none\" stroke=\"firebrick\" stroke-width=\"2\" points=\"" + line + "\"/>\n";
  for (std::size_t i : pts) {
    const TradePoint& p = s.points[i];
    const std::string label =
        p.varied == -1 ? "ref"
                       : fmt::format("{}={}", s.knobs[p.varied].key, num(p.knob[p.varied], 3));
    o += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"steelblue\"/>"
                     "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"10\">{}</text>\n",
                     X(p.cpu_s), Y(total_error(s, q, p)), X(p.cpu_s) + 6,
                     Y(total_error(s, q, p)) - 6, label);
  }
  return o + "</svg>\n";
}

}  // namespace granval::validation
