// granval theory / granval phase: NS and Grad predictions at (α, a) and the phase diagram of
// SPEC §3–§4 (theory module). No simulation; runs in milliseconds.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "granval/theory/coefficients.hpp"

namespace granval::cli {
namespace {

namespace gt = granval::theory;

struct TheoryArgs {
  double alpha = 0, a = 0;
  int d = 3;
  bool json = false;
};
struct PhaseArgs {
  double alpha = 0;
  int d = 3;
  std::optional<double> dT;
  bool json = false;
};

void check_alpha_d(const char* cmd, double alpha, int d) {
  if (!(alpha > 0.0 && alpha <= 1.0))
    throw UsageError(fmt::format("granval {}: --alpha = {}, expected 0 < alpha <= 1", cmd, alpha));
  if (d != 2 && d != 3)
    throw UsageError(fmt::format("granval {}: --d = {}, expected 2 or 3", cmd, d));
}

// SPEC §2: the project states its convention wherever it prints reduced numbers.
nlohmann::json convention_json(int d) {
  const gt::Convention c = gt::ns_convention(d);
  return {
      {"grad", "c_eta = 1, c_lambda/c_eta = 1 (SPEC §2); also a_LTu, gamma0, dT_LTy_max, a_LTy"},
      {"ns", fmt::format("SPEC §3 coefficients in the NS convention c_eta = {}, c_lambda = {}",
                         c.c_eta, c.c_lambda)},
      {"a", "the given a is used as is in each convention (a scales as c_eta)"},
      {"ns_c_eta", c.c_eta},
      {"ns_c_lambda", c.c_lambda}};
}

std::string num(double x) {
  return fmt::format("{:.8g}", x);
}

int run_theory(const TheoryArgs& o) {
  check_alpha_d("theory", o.alpha, o.d);
  if (!(o.a >= 0.0) || !std::isfinite(o.a))
    throw UsageError(fmt::format("granval theory: --a = {}, expected a >= 0", o.a));
  const gt::NSCoefficients ns = gt::ns_coefficients(o.alpha, o.d);
  const double g_ns = gt::gamma_ns(o.alpha, o.a, o.d);
  const gt::GradResult gr = gt::grad(o.alpha, o.a, o.d);
  const double aU = gt::a_LTu(o.alpha, o.d), g0 = gt::gamma0(o.alpha, o.d);
  const double dTm = gt::dT_LTy_max(o.alpha, o.d), aD = gt::a_Delta(o.alpha, o.d);

  if (o.json) {
    nlohmann::json j;
    j["alpha"] = o.alpha;
    j["d"] = o.d;
    j["a"] = o.a;
    j["zeta"] = ns.zeta;
    j["beta1"] = ns.beta1;
    j["beta2"] = ns.beta2;
    j["ns"] = {{"eta", ns.eta},
               {"kappa", ns.kappa},
               {"mu", ns.mu},
               {"lambda", ns.lambda},
               {"gamma", g_ns}};
    if (gr.physical) {
      const gt::GradSolution& s = gr.sol;
      j["grad"] = {{"gamma", s.gamma},     {"eta", s.eta},         {"lambda", s.lambda},
                   {"theta_x", s.theta_x}, {"theta_y", s.theta_y}, {"phi", s.phi}};
    } else {
      j["grad"] = nullptr;
      j["grad_error"] = gr.why;
    }
    j["a_LTu"] = aU;
    j["gamma0"] = g0;
    j["dT_LTy_max"] = dTm;
    j["convention"] = convention_json(o.d);
    fmt::print("{}\n", j.dump());
    return 0;
  }

  const gt::Convention c = gt::ns_convention(o.d);
  fmt::print("granval theory: alpha = {}, d = {}, a = {}\n", o.alpha, o.d, o.a);
  fmt::print(
      "convention: Grad c_eta = 1, c_lambda/c_eta = 1; NS c_eta = {}, c_lambda = {} "
      "(SPEC §2); a as given in each\n\n",
      c.c_eta, c.c_lambda);
  fmt::print("  {:<10} {:>14}\n", "zeta*", num(ns.zeta));
  fmt::print("  {:<10} {:>14}\n", "beta1", num(ns.beta1));
  fmt::print("  {:<10} {:>14}\n\n", "beta2", num(ns.beta2));
  const std::string dash = "-";
  auto grad_or = [&](double v) { return gr.physical ? num(v) : dash; };
  fmt::print("  {:<10} {:>14} {:>14}\n", "quantity", "NS", "Grad");
  fmt::print("  {:<10} {:>14} {:>14}\n", "gamma", num(g_ns), grad_or(gr.sol.gamma));
  fmt::print("  {:<10} {:>14} {:>14}\n", "eta*", num(ns.eta), grad_or(gr.sol.eta));
  fmt::print("  {:<10} {:>14} {:>14}\n", "lambda*", num(ns.lambda), grad_or(gr.sol.lambda));
  fmt::print("  {:<10} {:>14} {:>14}\n", "kappa*", num(ns.kappa), dash);
  fmt::print("  {:<10} {:>14} {:>14}\n", "mu*", num(ns.mu), dash);
  fmt::print("  {:<10} {:>14} {:>14}\n", "theta_x", "1", grad_or(gr.sol.theta_x));
  fmt::print("  {:<10} {:>14} {:>14}\n", "theta_y", "1", grad_or(gr.sol.theta_y));
  fmt::print("  {:<10} {:>14} {:>14}\n\n", "phi*", "0", grad_or(gr.sol.phi));
  if (!gr.physical) fmt::print("Grad: no physical solution: {}\n\n", gr.why);
  fmt::print("Grad closed forms (SPEC §4):\n");
  fmt::print("  {:<10} {:>14}\n", "a_LTu", num(aU));
  fmt::print("  {:<10} {:>14}\n", "a_Delta", num(aD));
  fmt::print("  {:<10} {:>14}\n", "gamma0", num(g0));
  fmt::print("  {:<10} {:>14}\n", "dT_LTy_max", num(dTm));
  return 0;
}

int run_phase(const PhaseArgs& o) {
  check_alpha_d("phase", o.alpha, o.d);
  if (o.dT && !(*o.dT >= 0.0 && std::isfinite(*o.dT)))
    throw UsageError(fmt::format("granval phase: --dT = {}, expected dT >= 0", *o.dT));
  const double aU = gt::a_LTu(o.alpha, o.d), dTm = gt::dT_LTy_max(o.alpha, o.d);
  std::optional<double> aL, am;
  if (o.dT) {
    aL = gt::a_LTy(o.alpha, *o.dT, o.d);
    am = gt::alpha_max_LTy(*o.dT, o.d);
  }
  if (o.json) {
    nlohmann::json j;
    j["alpha"] = o.alpha;
    j["d"] = o.d;
    j["a_LTu"] = aU;
    j["dT_LTy_max"] = dTm;
    if (o.dT) {
      j["dT"] = *o.dT;
      j["a_LTy"] = aL ? nlohmann::json(*aL) : nlohmann::json(nullptr);
      j["alpha_max_LTy"] = am ? nlohmann::json(*am) : nlohmann::json(nullptr);
    }
    j["convention"] = convention_json(o.d);
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print(
      "granval phase: alpha = {}, d = {} (Grad, convention c_eta = 1, c_lambda/c_eta = 1; "
      "SPEC §4)\n\n",
      o.alpha, o.d);
  fmt::print("  {:<14} {:>14}   {}\n", "a_LTu", num(aU), "gamma = 0 (LTu)");
  fmt::print("  {:<14} {:>14}   {}\n", "dT_LTy_max", num(dTm), "2 sqrt(|gamma(alpha, 0)|)");
  if (o.dT) {
    fmt::print("  {:<14} {:>14}\n", "dT", num(*o.dT));
    fmt::print("  {:<14} {:>14}   {}\n", "a_LTy", aL ? num(*aL) : std::string("none"),
               aL ? "gamma = -dT^2/4 (LTy)" : "LTy impossible: dT > dT_LTy_max");
    fmt::print("  {:<14} {:>14}   {}\n", "alpha_max_LTy", am ? num(*am) : std::string("none"),
               "largest alpha with an LTy state at this dT");
  }
  return 0;
}

}  // namespace

Command add_theory(CLI::App& app) {
  auto o = std::make_shared<TheoryArgs>();
  auto* sub = app.add_subcommand("theory", "NS and Grad 13-moment predictions at (alpha, a)");
  sub->add_option("--alpha", o->alpha, "coefficient of normal restitution, 0 < alpha <= 1")
      ->required();
  sub->add_option("--a", o->a, "reduced shear rate a >= 0")->required();
  sub->add_option("--d", o->d, "dimension: 3 (spheres) or 2 (disks)")->capture_default_str();
  sub->add_flag("--json", o->json, "one line of JSON instead of the table");
  return {sub, [o]() { return run_theory(*o); }};
}

Command add_phase(CLI::App& app) {
  auto o = std::make_shared<PhaseArgs>();
  auto* sub = app.add_subcommand("phase", "Grad phase diagram: a_LTu, dT_LTy_max, a_LTy(dT)");
  sub->add_option("--alpha", o->alpha, "coefficient of normal restitution, 0 < alpha <= 1")
      ->required();
  sub->add_option("--d", o->d, "dimension: 3 (spheres) or 2 (disks)")->capture_default_str();
  sub->add_option("--dT", o->dT, "reduced applied temperature gradient dT* >= 0");
  sub->add_flag("--json", o->json, "one line of JSON instead of the table");
  return {sub, [o]() { return run_phase(*o); }};
}

}  // namespace granval::cli
