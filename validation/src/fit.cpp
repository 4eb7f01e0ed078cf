#include "granval/validation/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace granval::validation {

namespace {

// Legendre P_k(ξ), P_k'(ξ), P_k''(ξ) for k = 0 … D by the three-term recurrence
// (k+1) P_{k+1} = (2k+1) ξ P_k − k P_{k−1} and P'_{k+1} = P'_{k−1} + (2k+1) P_k,
// P''_{k+1} = P''_{k−1} + (2k+1) P'_k.
constexpr int kMaxDegree = 15;
using Row = std::array<double, kMaxDegree + 1>;
void legendre(double xi, int D, Row& p, Row& dp, Row& d2p) {
  p.fill(0.0);
  dp.fill(0.0);
  d2p.fill(0.0);
  p[0] = 1.0;
  if (D >= 1) {
    p[1] = xi;
    dp[1] = 1.0;
  }
  for (int k = 1; k < D; ++k) {
    p[k + 1] = ((2 * k + 1) * xi * p[k] - k * p[k - 1]) / (k + 1);
    dp[k + 1] = dp[k - 1] + (2 * k + 1) * p[k];
    d2p[k + 1] = d2p[k - 1] + (2 * k + 1) * dp[k];
  }
}

}  // namespace

PolyFit fit_poly(std::span<const double> x, std::span<const double> y, int degree) {
  if (x.size() != y.size())
    throw std::invalid_argument("fit_poly: " + std::to_string(x.size()) + " abscissae but " +
                                std::to_string(y.size()) + " values");
  if (degree < 0 || degree > kMaxDegree)
    throw std::invalid_argument("fit_poly: degree " + std::to_string(degree) +
                                ", expected 0 <= degree <= " + std::to_string(kMaxDegree));
  if (x.size() < static_cast<std::size_t>(degree) + 1)
    throw std::invalid_argument("fit_poly: degree " + std::to_string(degree) + " needs at least " +
                                std::to_string(degree + 1) + " points, got " +
                                std::to_string(x.size()));
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  if (!(*hi > *lo)) throw std::invalid_argument("fit_poly: abscissae span no interval");
  PolyFit f;
  f.degree = degree;
  f.center = 0.5 * (*hi + *lo);
  f.scale = 0.5 * (*hi - *lo);
  const int n = static_cast<int>(x.size());
  Eigen::MatrixXd V(n, degree + 1);
  Eigen::VectorXd b(n);
  Row p, dp, d2p;
  for (int i = 0; i < n; ++i) {
    legendre((x[i] - f.center) / f.scale, degree, p, dp, d2p);
    for (int k = 0; k <= degree; ++k) V(i, k) = p[k];
    b(i) = y[i];
  }
  const Eigen::VectorXd c = V.colPivHouseholderQr().solve(b);
  f.coef.assign(c.data(), c.data() + c.size());
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(V).singularValues();
  f.condition = sv(0) / sv(sv.size() - 1);
  return f;
}

double PolyFit::operator()(double x) const {
  Row p, dp, d2p;
  legendre((x - center) / scale, degree, p, dp, d2p);
  double s = 0.0;
  for (int k = 0; k <= degree; ++k) s += coef[k] * p[k];
  return s;
}

double PolyFit::d1(double x) const {
  Row p, dp, d2p;
  legendre((x - center) / scale, degree, p, dp, d2p);
  double s = 0.0;
  for (int k = 0; k <= degree; ++k) s += coef[k] * dp[k];
  return s / scale;
}

double PolyFit::d2(double x) const {
  Row p, dp, d2p;
  legendre((x - center) / scale, degree, p, dp, d2p);
  double s = 0.0;
  for (int k = 0; k <= degree; ++k) s += coef[k] * d2p[k];
  return s / (scale * scale);
}

}  // namespace granval::validation
