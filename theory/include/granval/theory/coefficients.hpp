// Navier–Stokes level (SPEC §3) and Grad 13-moment (SPEC §4) transport of a dilute granular
// gas of inelastic smooth hard spheres (d = 3) or disks (d = 2). Reduced quantities throughout;
// convention: Grad's (c_η = 1, c_λ/c_η = 1) unless a function says otherwise (SPEC §2).
#pragma once

#include <optional>
#include <string>

namespace granval::theory {

// α-dependent collision integrals (SPEC §3).
double zeta_star(double alpha, int d);   // ζ*
double beta1(double alpha, int d);       // β1
double beta2(double alpha, int d);       // β2

struct NSCoefficients {
  double zeta, beta1, beta2;
  double eta, kappa, mu, lambda;         // η*_NS, κ*_NS, μ*_NS, λ*_NS = κ* − μ*
};
NSCoefficients ns_coefficients(double alpha, int d);
double gamma_ns(double alpha, double a, int d);  // γ_NS(α, a), linear in a²

// Grad's solution of [B.4–B.8] with [G.γ] on the physical branch (SPEC §4).
struct GradSolution {
  double gamma = 0, eta = 0, lambda = 0, theta_x = 0, theta_y = 0, phi = 0;
};
struct GradResult {
  bool physical = false;      // false: a ≥ a_Δ or no real root; `why` says which
  std::string why;            // empty when physical
  GradSolution sol;           // meaningful only when physical
};
GradResult grad(double alpha, double a, int d);
// Residuals of [B.4]…[B.8] and of [G.γ] at a solution (for tests and diagnostics).
struct GradResiduals { double b4, b5, b6, b7, b8, g_gamma; };
GradResiduals grad_residuals(double alpha, double a, int d, const GradSolution& s);

// Closed forms and the phase diagram (SPEC §4).
double a_LTu(double alpha, int d);               // γ = 0
double a_Delta(double alpha, int d);             // edge of Grad's physical range
double gamma0(double alpha, int d);              // γ(α, a → 0)
GradSolution grad_a0(double alpha, int d);       // a → 0 limit; phi holds φ*/a
double dT_LTy(double alpha, double a, int d);    // 2 sqrt(|γ|) for γ < 0, else 0
double dT_LTy_max(double alpha, int d);          // 2 sqrt(|γ(α, 0)|)
// a_LTy(α, δT*) solves γ(α, a) = −δT*²/4 on [0, a_LTu]; nullopt if δT* > dT_LTy_max(α).
std::optional<double> a_LTy(double alpha, double dT, int d);
// Largest α at which LTy exists for δT* (dT_LTy_max(α) = δT*); nullopt if none in (0, 1).
std::optional<double> alpha_max_LTy(double dT, int d);

}  // namespace granval::theory
