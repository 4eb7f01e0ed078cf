#include "granval/sim/progress.hpp"

#include <cstdio>

namespace granval::sim {

Progress::Progress(std::string label, bool enabled, double every_s)
    : label_(std::move(label)), enabled_(enabled), every_s_(every_s),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(const char* phase, double sim_time, double coll_per_particle,
                      double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < every_s_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 1e-6 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "%s: %-8s t = %9.2f  coll/particle = %8.2f  rate = %7.2f t/s  %5.1f%%  ETA %6.0f s\n",
               label_.c_str(), phase, sim_time, coll_per_particle,
               elapsed > 0 ? sim_time / elapsed : 0.0, 100.0 * fraction, eta);
}

void Progress::message(const std::string& text) {
  if (!enabled_) return;
  std::fprintf(stderr, "%s: %s\n", label_.c_str(), text.c_str());
}

void Progress::finish(double sim_time, double coll_per_particle) {
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s: done     t = %9.2f  coll/particle = %8.2f  in %.1f s\n",
               label_.c_str(), sim_time, coll_per_particle, elapsed);
}

}  // namespace granval::sim
