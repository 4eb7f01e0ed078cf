// validation::measure: SPEC §5–§6 reduction of LayerProfiles (see measure.hpp for the method).
#include "granval/validation/measure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "granval/theory/coefficients.hpp"
#include "granval/validation/fit.hpp"

namespace granval::validation {

using sim::Field;

std::vector<int> bulk_layers(const sim::LayerProfiles& p, const MeasureOptions& opt) {
  const bool hot_is_upper = p.meta.T_hi >= p.meta.T_lo;
  const int lo = hot_is_upper ? opt.skip_cold : opt.skip_hot;
  const int hi = hot_is_upper ? opt.skip_hot : opt.skip_cold;
  std::vector<int> out;
  for (int l = lo; l < p.n_layers - hi; ++l) out.push_back(l);
  return out;
}

namespace {

// The reduced numbers of one reduction, in a flat array so that the jackknife treats them alike.
enum Q : int {
  qa,
  qgamma,
  qPhi,
  qK,
  qdT,
  qp,
  qeta,
  qlambda,
  qtheta_x,
  qtheta_y,
  qphi,
  qp_unif,
  qdT_K1,
  qh,
  qT_lo,
  qT_hi,
  qn_lo,
  qn_hi,
  qslip_lo,
  qslip_hi,
  kQ
};
using Reduced = std::array<double, kQ>;

// Layer means of the fields measure() uses, over some set of bins.
constexpr std::array<Field, 10> kFields = {Field::n,   Field::ux,  Field::T,   Field::Pxx,
                                           Field::Pyy, Field::Pzz, Field::Pxy, Field::qx,
                                           Field::qy,  Field::uy};
using Means = std::array<std::vector<double>, kFields.size()>;
constexpr int idx(Field f) {
  for (std::size_t i = 0; i < kFields.size(); ++i)
    if (kFields[i] == f) return static_cast<int>(i);
  return -1;
}

// What every reduction of one set of profiles shares: its metadata and geometry.
struct Setup {
  Setup(const sim::LayerProfiles& P, std::vector<int> bulk_layers)
      : meta(P.meta),
        d(P.meta.d),
        sigma_pow(std::pow(P.meta.sigma, P.meta.d - 1)),
        Lambda(theory::Lambda_d(P.meta.d)),
        y_lo(P.y_edges.front()),
        y_hi(P.y_edges.back()),
        h(y_hi - y_lo),
        n_layers(P.n_layers),
        bulk(std::move(bulk_layers)) {
    for (int L : bulk) y.push_back(P.y_center(L));
  }
  const sim::RunMeta& meta;
  int d;
  double sigma_pow;  // σ^{d−1}
  double Lambda;     // Λ_d
  double y_lo, y_hi, h;
  int n_layers;
  std::vector<int> bulk;
  std::vector<double> y;  // bulk layer centres
};

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// One full reduction of layer means (SPEC §5–§6), internal units in, SPEC §6 units out.
Reduced reduce(const Means& M, const Setup& S, int degree, int wdeg) {
  const std::size_t nb = S.bulk.size();
  std::vector<double> u(nb), T(nb), n(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    u[i] = M[idx(Field::ux)][S.bulk[i]];
    T[i] = M[idx(Field::T)][S.bulk[i]];
    n[i] = M[idx(Field::n)][S.bulk[i]];
  }
  const PolyFit fu = fit_poly(S.y, u, degree);  // u_x(y)
  std::vector<double> ufit(nb);
  for (std::size_t i = 0; i < nb; ++i) ufit[i] = fu(S.y[i]);
  const PolyFit fTu = fit_poly(ufit, T, degree);  // T(u_x), abscissa from the smooth u_x fit
  const PolyFit fTy = fit_poly(S.y, T, degree);  // T(y): ∂_yT for the heat fluxes (also at a = 0)
  // Wall values: fits of T^{3/2}(y) and n^{−3/2}(y), extrapolated. With p and a uniform
  // (SPEC §5 hypotheses) ∂_y(T^{3/2}) = (3/2) K ∂_sT and ∂²_y(T^{3/2}) = −3K²mγ T^{−1/2}, so
  // T^{3/2} is nearly linear in y (exactly for LTu) and extrapolates far better than T itself;
  // n = p/T makes n^{−3/2} ∝ T^{3/2} likewise.
  std::vector<double> psi(nb), chi(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    psi[i] = std::pow(T[i], 1.5);
    chi[i] = std::pow(n[i], -1.5);
  }
  const PolyFit fpsi = fit_poly(S.y, psi, wdeg);
  const PolyFit fchi = fit_poly(S.y, chi, wdeg);
  auto T_of_y = [&](double y) {
    const double v = fpsi(y);
    return v > 0 ? std::pow(v, 2.0 / 3.0) : std::numeric_limits<double>::quiet_NaN();
  };
  auto n_of_y = [&](double y) {
    const double v = fchi(y);
    return v > 0 ? std::pow(v, -2.0 / 3.0) : std::numeric_limits<double>::quiet_NaN();
  };
  // Slips: u_x is linear in s (ds = ν dy, SPEC §5), so u_x is fitted against s and extrapolated
  // in s. s(y) is integrated (Simpson, 16 sub-intervals per layer) from ν = n sqrt(T) σ^{d−1}/Λ_d
  // of the wall fits above.
  const int sub = 16, nodes = S.n_layers * sub;
  const double dy = (S.y_hi - S.y_lo) / nodes;
  std::vector<double> s_node(nodes + 1, 0.0);
  auto nu_of_y = [&](double y) {
    return n_of_y(y) * std::sqrt(T_of_y(y)) * S.sigma_pow / S.Lambda;
  };
  double prev = nu_of_y(S.y_lo);
  for (int k = 2; k <= nodes; k += 2) {
    const double mid = nu_of_y(S.y_lo + (k - 1) * dy), next = nu_of_y(S.y_lo + k * dy);
    s_node[k] = s_node[k - 2] + dy / 3.0 * (prev + 4.0 * mid + next);
    prev = next;
  }
  std::vector<double> s_bulk(nb);
  for (std::size_t i = 0; i < nb; ++i) s_bulk[i] = s_node[S.bulk[i] * sub + sub / 2];
  const bool s_ok = std::isfinite(s_node[nodes]);
  const PolyFit fus = s_ok ? fit_poly(s_bulk, u, wdeg) : PolyFit{};

  Reduced r;
  r.fill(std::numeric_limits<double>::quiet_NaN());
  // SPEC §6 units: T_r = T(−h/2), n_r = n(−h/2) (bulk fits extrapolated), τ_r = 1/ν(−h/2),
  // ν = p/η0 = n sqrt(T) σ^{d−1}/Λ_d (m = 1, c_η = 1), length unit ℓ_r = sqrt(T_r)/ν_r.
  const double T_r = T_of_y(S.y_lo), n_r = n_of_y(S.y_lo);
  const double nu_r = n_r * std::sqrt(T_r) * S.sigma_pow / S.Lambda;
  const double ell_r = std::sqrt(T_r) / nu_r;
  const double lam_pref = S.d * (S.d + 2) / (2.0 * (S.d - 1));  // λ0 = lam_pref η0/m (SPEC §2)

  double sa = 0, sg = 0, sPhi = 0, seta = 0, stx = 0, sty = 0;
  double sgq = 0, sgqx = 0, sgg = 0;
  std::vector<double> p(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    const int L = S.bulk[i];
    const double yi = S.y[i];
    const double Pxx = M[idx(Field::Pxx)][L], Pyy = M[idx(Field::Pyy)][L];
    const double Pzz = S.d == 3 ? M[idx(Field::Pzz)][L] : 0.0;
    p[i] = (Pxx + Pyy + Pzz) / S.d;  // p = Tr(P)/d (SPEC §2)
    const double nu = n[i] * std::sqrt(T[i]) * S.sigma_pow / S.Lambda;
    const double dudy = fu.d1(yi);
    const double a = dudy / nu;  // a = ν⁻¹ ∂_y u_x (SPEC §2)
    const double Tf = fTu(ufit[i]), dTu = fTu.d1(ufit[i]), d2Tu = fTu.d2(ufit[i]);
    sa += a;
    sg += -a * a * d2Tu / 2.0;  // ∂²T/∂u_x² = −2mγ/a² (SPEC §5)
    sPhi += a * a * (Tf * d2Tu - 0.5 * dTu * dTu) / T_r;  // T T'' − ½T'² = Φ/a² (SPEC §5)
    seta += -M[idx(Field::Pxy)][L] / (p[i] * a);          // η* = −P_xy/(p a) (SPEC §6)
    stx += Pxx / p[i];
    sty += Pyy / p[i];
    // q_y = −λ0 λ* ∂_yT, q_x = λ0 φ* ∂_yT (SPEC §4): least-squares constant λ*, φ* over the
    // bulk (robust where ∂_yT crosses zero, e.g. at the maximum of an XTu profile).
    // ∂_yT from the direct T(y) fit: the chain rule through T(u_x) is 0/0 without shear.
    const double g = lam_pref * std::sqrt(T[i]) * S.Lambda / S.sigma_pow * fTy.d1(yi);
    sgq += g * M[idx(Field::qy)][L];
    sgqx += g * M[idx(Field::qx)][L];
    sgg += g * g;
  }
  const double N = static_cast<double>(nb);
  const double pbar = mean_of(p);
  double var = 0;
  for (double x : p) var += (x - pbar) * (x - pbar);
  r[qa] = sa / N;
  r[qgamma] = sg / N;
  r[qPhi] = sPhi / N;
  r[qp] = pbar / (n_r * T_r);
  r[qK] = pbar / (n_r * T_r);  // K = p_bulk/(n_r T_r) (SPEC §6)
  r[qeta] = seta / N;
  r[qtheta_x] = stx / N;
  r[qtheta_y] = sty / N;
  r[qlambda] = -sgq / sgg;
  r[qphi] = sgqx / sgg;
  r[qp_unif] = std::sqrt(var / N) / pbar;
  r[qh] = S.h / ell_r;
  const double T_hi = T_of_y(S.y_hi);
  // δT* = (1/(K sqrt(m))) ΔT/h, ΔT from the extrapolated wall values (SPEC §5 end, §6).
  r[qdT_K1] = (T_hi - T_r) / T_r / r[qh];
  r[qdT] = r[qdT_K1] / r[qK];
  r[qT_lo] = T_r / S.meta.T_lo;
  r[qT_hi] = T_hi / S.meta.T_lo;
  r[qn_lo] = n_r / S.meta.n_mean;
  r[qn_hi] = n_of_y(S.y_hi) / S.meta.n_mean;
  const double vth = std::sqrt(2.0 * S.meta.T_lo);
  if (s_ok) {
    r[qslip_lo] = (fus(s_node.front()) - S.meta.U_lo) / vth;
    r[qslip_hi] = (S.meta.U_hi - fus(s_node.back())) / vth;
  }
  return r;
}

// Per-bin layer means: bins of `width` consecutive blocks (a trailing partial bin is dropped).
std::vector<Means> bin_means(const sim::LayerProfiles& P, int width) {
  const int nbins = P.n_blocks / width;
  std::vector<Means> out(nbins);
  for (int b = 0; b < nbins; ++b)
    for (std::size_t f = 0; f < kFields.size(); ++f) {
      out[b][f].assign(P.n_layers, 0.0);
      for (int k = 0; k < width; ++k)
        for (int L = 0; L < P.n_layers; ++L)
          out[b][f][L] += P.at(kFields[f], b * width + k, L) / width;
    }
  return out;
}

Means average(const std::vector<Means>& bins, int skip) {
  Means m;
  const int n = static_cast<int>(bins.size()) - (skip >= 0 ? 1 : 0);
  for (std::size_t f = 0; f < kFields.size(); ++f) {
    m[f].assign(bins[0][f].size(), 0.0);
    for (int b = 0; b < static_cast<int>(bins.size()); ++b) {
      if (b == skip) continue;
      for (std::size_t L = 0; L < m[f].size(); ++L) m[f][L] += bins[b][f][L] / n;
    }
  }
  return m;
}

// Mean lag-1 autocorrelation of the bin series of n, u_x, T, P_xy, q_y over the bulk layers.
double lag1_autocorr(const std::vector<Means>& bins, const std::vector<int>& bulk) {
  double s = 0;
  int count = 0;
  const int B = static_cast<int>(bins.size());
  for (Field f : {Field::n, Field::ux, Field::T, Field::Pxy, Field::qy})
    for (int L : bulk) {
      double mean = 0;
      for (int b = 0; b < B; ++b) mean += bins[b][idx(f)][L] / B;
      double c0 = 0, c1 = 0;
      for (int b = 0; b < B; ++b) {
        const double x = bins[b][idx(f)][L] - mean;
        c0 += x * x;
        if (b + 1 < B) c1 += x * (bins[b + 1][idx(f)][L] - mean);
      }
      if (c0 > 0) {
        s += c1 / c0;
        ++count;
      }
    }
  return count > 0 ? s / count : 0.0;
}

std::string fmt_value(const Value& v) {
  return fmt::format("{:.4g} ± {:.2g}", v.value, v.err);
}

// Standard normal CDF.
double norm_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

}  // namespace

Classification classify_measured(const Value& gamma, const Value& Phi, double sign_sigmas,
                                 theory::SignBands bands) {
  auto band_of = [&](const Value& v, double theory_band) {
    const double e = std::isfinite(v.err) ? v.err : 0.0;
    return std::max(sign_sigmas * e, theory_band);
  };
  const double bg = band_of(gamma, bands.gamma), bp = band_of(Phi, bands.phi);
  Classification c;
  // Without a finite error a sign is not significant (issue 13: never counted as certain).
  c.gamma_sign = std::isfinite(gamma.err) ? theory::sign_with_band(gamma.value, bg) : 0;
  c.Phi_sign = std::isfinite(Phi.err) ? theory::sign_with_band(Phi.value, bp) : 0;
  c.cls = theory::classify(gamma.value, Phi.value, {bg, bp});
  // Probability that the true value has the sign it was classified with (x_true ~ N(x, σ²)).
  auto prob = [](const Value& v, int sign, double band) {
    const double e = std::isfinite(v.err) && v.err > 0 ? v.err : 0.0;
    if (e == 0.0) {
      const int s = v.value > band ? 1 : (v.value < -band ? -1 : 0);
      return s == sign ? 1.0 : 0.0;
    }
    if (sign > 0) return norm_cdf(v.value / e);
    if (sign < 0) return norm_cdf(-v.value / e);
    return norm_cdf((band - v.value) / e) - norm_cdf((-band - v.value) / e);
  };
  // A sign without an error estimate is undetermined, never certain (issue 13): no class.
  const bool determined = std::isfinite(gamma.err) && std::isfinite(Phi.err) &&
                          std::isfinite(gamma.value) && std::isfinite(Phi.value);
  if (!determined) c.cls = theory::FlowClass::Undefined;
  c.confidence = c.cls == theory::FlowClass::Undefined
                     ? 0.0
                     : prob(gamma, c.gamma_sign, bg) * prob(Phi, c.Phi_sign, bp);
  auto describe = [&](const char* name, const Value& v, int sign, double band) {
    const double e = std::isfinite(v.err) && v.err > 0 ? v.err : 0.0;
    const std::string sig = e > 0 ? fmt::format("{:.1f}σ", std::abs(v.value) / e) : "no error";
    if (sign == 0)
      return fmt::format("{} = {} (0: |{}| <= band {:.2g}, {})", name, fmt_value(v), name, band,
                         sig);
    return fmt::format("{} = {} ({}, {})", name, fmt_value(v), sign > 0 ? ">0" : "<0", sig);
  };
  c.reason = describe("γ", gamma, c.gamma_sign, bg) + "; " + describe("Φ", Phi, c.Phi_sign, bp) +
             " → " + std::string(theory::class_name(c.cls));
  if (!determined)
    c.reason += " (undetermined: γ or Φ has no finite value and error estimate)";
  else if (c.cls == theory::FlowClass::Undefined)
    c.reason += " (γ > 0 with Φ >= 0 is not a state)";
  return c;
}

Measured measure(const sim::LayerProfiles& P, const MeasureOptions& opt) {
  const auto& meta = P.meta;
  const std::string who = meta.case_name.empty() ? "" : " (case " + meta.case_name + ")";
  if (meta.d != 2 && meta.d != 3)
    throw std::invalid_argument(fmt::format("measure: d = {}, expected 2 or 3{}", meta.d, who));
  if (P.n_layers <= 0 || P.n_blocks <= 0)
    throw std::invalid_argument(fmt::format("measure: empty profiles ({} blocks × {} layers){}",
                                            P.n_blocks, P.n_layers, who));
  if (static_cast<int>(P.y_edges.size()) != P.n_layers + 1)
    throw std::invalid_argument(
        fmt::format("measure: {} layer edges for {} layers{}", P.y_edges.size(), P.n_layers, who));
  for (const auto& v : P.data)
    if (v.size() != static_cast<std::size_t>(P.n_blocks) * P.n_layers)
      throw std::invalid_argument("measure: field arrays do not match n_blocks × n_layers" + who);
  if (opt.degree < 2 || opt.degree > 12)
    throw std::invalid_argument(
        fmt::format("measure: degree = {}, expected 2 <= degree <= 12", opt.degree));
  if (opt.wall_degree < 1 || opt.wall_degree > 12)
    throw std::invalid_argument(
        fmt::format("measure: wall_degree = {}, expected 1 <= wall_degree <= 12", opt.wall_degree));
  if (opt.skip_cold < 0 || opt.skip_hot < 0)
    throw std::invalid_argument(fmt::format("measure: skip_cold = {}, skip_hot = {}, expected >= 0",
                                            opt.skip_cold, opt.skip_hot));
  if (!(meta.sigma > 0) || !(meta.n_mean > 0))
    throw std::invalid_argument(
        fmt::format("measure: meta.sigma = {}, meta.n_mean = {}, expected > 0{}", meta.sigma,
                    meta.n_mean, who));
  for (Field f : kFields) {
    if (f == Field::Pzz && meta.d == 2) continue;
    for (int b = 0; b < P.n_blocks; ++b)
      for (int L = 0; L < P.n_layers; ++L) {
        const double x = P.at(f, b, L);
        if (!std::isfinite(x))
          throw std::invalid_argument(
              fmt::format("measure: non-finite {} = {} in block {}, layer {}{}", sim::field_name(f),
                          x, b, L, who));
        if ((f == Field::n || f == Field::T) && !(x > 0))
          throw std::invalid_argument(
              fmt::format("measure: {} = {} in block {}, layer {}, expected > 0{}",
                          sim::field_name(f), x, b, L, who));
      }
  }

  // Bulk layers: the hot wall is the upper one unless meta.T_lo > meta.T_hi.
  const bool hot_is_upper = meta.T_hi >= meta.T_lo;
  const int skip_lo = hot_is_upper ? opt.skip_cold : opt.skip_hot;
  const int skip_hi = hot_is_upper ? opt.skip_hot : opt.skip_cold;
  const std::vector<int> bulk = bulk_layers(P, opt);
  const int nbulk = P.n_layers - skip_lo - skip_hi;
  const int need = std::max(opt.degree, opt.wall_degree) + 2;
  if (nbulk < need)
    throw std::invalid_argument(fmt::format(
        "measure: {} bulk layers ({} layers − {} at y = −h/2 − {} at y = +h/2) are too few for "
        "degree-{} fits (need at least {}){}",
        nbulk, P.n_layers, skip_lo, skip_hi, opt.degree, need, who));

  const Setup S(P, bulk);

  Measured m;
  m.case_name = meta.case_name;
  m.method = meta.method;
  m.seed = meta.seed;
  m.d = meta.d;
  m.alpha = meta.alpha;
  m.T_ratio = meta.T_ratio;
  m.dU = meta.dU;
  m.cost = meta.cost;
  m.bulk_layers = S.bulk;
  m.degree = opt.degree;
  m.wall_degree = opt.wall_degree;
  m.blocks = P.n_blocks;
  m.stop = meta.stop;
  m.start = meta.start;
  m.warmup_time = meta.warmup_time;
  m.sampled_time = P.n_blocks > 0 ? P.t_end.back() - P.t_start.front() : 0.0;
  m.convention = kConvention;

  // Bins: start from single blocks; re-bin in pairs while the lag-1 autocorrelation of the bin
  // series is significant. Its standard error under independence is taken as 1/sqrt(B·5): the
  // mean runs over 5 fields (n, u_x, T, P_xy, q_y) treated as independent, while the layers of
  // one field are treated as fully correlated (conservative for the layer average).
  std::string notes;
  int width = 1;
  std::vector<Means> bins = bin_means(P, width);
  while (bins.size() >= 2) {
    const int B = static_cast<int>(bins.size());
    const double r1 = lag1_autocorr(bins, S.bulk);
    const double se = 1.0 / std::sqrt(5.0 * B);
    if (width == 1) m.block_autocorr = r1;
    const bool significant = r1 + 1.0 / B > opt.autocorr_sigmas * se;  // E[r1] ≈ −1/B if iid
    if (!significant) {
      if (width > 1)
        notes += fmt::format(
            "re-binned blocks in groups of {} (lag-1 autocorrelation now {:.3f}); ", width, r1);
      break;
    }
    if (B / 2 < 4) {
      notes += fmt::format(
          "WARNING: lag-1 block autocorrelation {:.3f} significant (> {:.2f}σ) "
          "with {} bins; errors may be underestimated; ",
          r1, opt.autocorr_sigmas, B);
      break;
    }
    notes += fmt::format("lag-1 autocorrelation {:.3f} of {} bins is significant; ", r1, B);
    width *= 2;
    bins = bin_means(P, width);
  }
  m.bins = static_cast<int>(bins.size());

  const Reduced full = reduce(average(bins, -1), S, opt.degree, opt.wall_degree);
  Reduced err;
  err.fill(std::numeric_limits<double>::quiet_NaN());
  const int B = m.bins;
  if (B >= 2) {
    // Delete-one jackknife over bins of the whole reduction (fits included):
    // σ² = (B−1)/B Σ_j (θ_(j) − θ_(·))².
    std::vector<Reduced> jk(B);
    for (int j = 0; j < B; ++j) jk[j] = reduce(average(bins, j), S, opt.degree, opt.wall_degree);
    for (int q = 0; q < kQ; ++q) {
      double mean = 0;
      for (int j = 0; j < B; ++j) mean += jk[j][q] / B;
      double ss = 0;
      for (int j = 0; j < B; ++j) ss += (jk[j][q] - mean) * (jk[j][q] - mean);
      err[q] = std::sqrt((B - 1.0) / B * ss);
    }
    notes += fmt::format("errors: delete-one jackknife over {} bins of {} block(s); ", B, width);
  } else {
    notes += "errors: not available (a single time block); ";
  }
  auto V = [&](Q q) { return Value{full[q], err[q]}; };
  m.a = V(qa);
  m.gamma = V(qgamma);
  m.Phi = V(qPhi);
  m.K = V(qK);
  m.dT = V(qdT);
  m.p = V(qp);
  m.eta = V(qeta);
  m.lambda = V(qlambda);
  m.theta_x = V(qtheta_x);
  m.theta_y = V(qtheta_y);
  m.phi = V(qphi);
  m.p_uniformity = V(qp_unif);
  m.dT_K1 = V(qdT_K1);
  m.h = V(qh);
  m.walls = {V(qT_lo), V(qT_hi), V(qn_lo), V(qn_hi), V(qslip_lo), V(qslip_hi)};

  m.classification = classify_measured(m.gamma, m.Phi, opt.sign_sigmas);

  notes = fmt::format(
              "bulk layers {}..{} of {} ({} skipped at the cold wall, {} at the hot wall "
              "y = {}h/2); ",
              S.bulk.front(), S.bulk.back(), P.n_layers, opt.skip_cold, opt.skip_hot,
              hot_is_upper ? "+" : "−") +
          fmt::format(
              "degree-{} Legendre least-squares fits of u_x(y), T(u_x); wall values: "
              "degree-{} fits of T^(3/2)(y), n^(-3/2)(y) and of u_x(s) (s = ∫ν dy) over "
              "the bulk, extrapolated to y = ±h/2; T_r = T(−h/2), n_r = n(−h/2); ",
              opt.degree, opt.wall_degree) +
          notes +
          fmt::format("K = {}; δT* with K = 1 (seed's convention): {}; h = {} in τ_r sqrt(T_r/m)",
                      fmt_value(m.K), fmt_value(m.dT_K1), fmt_value(m.h));
  if (opt.degree_scan) {
    const Means all = average(bins, -1);
    for (int D : {opt.degree - 1, opt.degree + 1}) {
      if (D < 2 || nbulk < D + 2) continue;
      const Reduced r = reduce(all, S, D, opt.wall_degree);
      m.degree_scan.push_back({D, r[qa], r[qgamma], r[qPhi]});
      notes += fmt::format("; degree {}: a = {:.4g}, γ = {:.4g}, Φ = {:.4g}", D, r[qa], r[qgamma],
                           r[qPhi]);
    }
  }
  m.notes = notes;
  return m;
}

}  // namespace granval::validation
