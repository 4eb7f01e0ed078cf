// Progress of a long run on stderr (DESIGN: rate, ETA), at most one line per `every_s`
// wall-clock seconds: phase, simulated time, collisions per particle, rate, ETA.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace granval::sim {

class Progress {
 public:
  Progress(std::string label, bool enabled, double every_s = 2.0);
  // fraction: of the whole run, in [0, 1]; phase: "warm-up" or "sampling".
  void update(const char* phase, double sim_time, double coll_per_particle, double fraction);
  void finish(double sim_time, double coll_per_particle);
  void message(const std::string& text);  // one line "label: text" (when enabled)

 private:
  std::string label_;
  bool enabled_;
  double every_s_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace granval::sim
