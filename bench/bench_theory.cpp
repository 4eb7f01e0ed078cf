// Cost of the theory module's main calls (recorded in bench/RESULTS.md, "Theory").
#include <benchmark/benchmark.h>

#include "granval/theory/coefficients.hpp"
#include "granval/theory/profiles.hpp"

namespace gt = granval::theory;

// One Grad solution at (α, a): quadratic [G.γ], root selection, 5×5 Eigen solve.
static void BM_Grad(benchmark::State& st) {
  double a = 0.3;
  for (auto _ : st) {
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(gt::grad(0.9, a, 3));
  }
}
BENCHMARK(BM_Grad);

// One a_LTy(α, δT*): GSL brent on [0, a_LTu] with a Grad solution per iteration.
static void BM_ALTy(benchmark::State& st) {
  double dT = 0.15;
  for (auto _ : st) {
    benchmark::DoNotOptimize(dT);
    benchmark::DoNotOptimize(gt::a_LTy(0.9, dT, 3));
  }
}
BENCHMARK(BM_ALTy);

// alpha_max_LTy(δT*): peak search plus brent in α.
static void BM_AlphaMaxLTy(benchmark::State& st) {
  double dT = 0.15;
  for (auto _ : st) {
    benchmark::DoNotOptimize(dT);
    benchmark::DoNotOptimize(gt::alpha_max_LTy(dT, 3));
  }
}
BENCHMARK(BM_AlphaMaxLTy);

// Profile: one y(s) (closed form) and one s_of_y (Newton) for a CTy-class profile.
static void BM_ProfileY(benchmark::State& st) {
  const gt::Profile p(-0.02, 0.1, 1.0, 0.5, 1.0);
  double s = 12.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(p.y(s));
  }
}
BENCHMARK(BM_ProfileY);

static void BM_ProfileSOfY(benchmark::State& st) {
  const gt::Profile p(-0.02, 0.1, 1.0, 0.5, 1.0);
  double y = 7.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(y);
    benchmark::DoNotOptimize(p.s_of_y(y));
  }
}
BENCHMARK(BM_ProfileSOfY);

BENCHMARK_MAIN();
