// Least-squares polynomial fits used by validation::measure (SPEC §6: "polynomial fits
// (typically 5th degree) … in the bulk"). The abscissa is centred and scaled to ξ ∈ [−1, 1]
// over the fitted points and the basis is Legendre P_0 … P_D(ξ), so the design matrix stays
// well conditioned; the system is solved by column-pivoted Householder QR (Eigen), never by
// normal equations.
#pragma once

#include <span>
#include <vector>

namespace granval::validation {

struct PolyFit {
  int degree = 0;
  double center = 0.0, scale = 1.0;   // ξ = (x − center)/scale
  std::vector<double> coef;           // Legendre coefficients c_0 … c_D
  double condition = 0.0;             // 2-norm condition number of the design matrix
  double operator()(double x) const;  // value
  double d1(double x) const;          // d/dx
  double d2(double x) const;          // d²/dx²
};

// Throws std::invalid_argument if x and y differ in size, if there are fewer than degree + 1
// points or if the abscissae span no interval.
PolyFit fit_poly(std::span<const double> x, std::span<const double> y, int degree);

}  // namespace granval::validation
