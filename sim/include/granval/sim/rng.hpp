// The random number generator of every simulator: xoshiro256++ (Blackman & Vigna 2019),
// seeded through splitmix64. One instance per simulator (DESIGN: the same seed and settings
// give bit-identical output on the same build). Its whole state is the 4 words plus the cached
// normal deviate, so a checkpoint stores it exactly.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace granval::sim {

class Rng {
 public:
  struct State {
    std::array<std::uint64_t, 4> s{};
    double cached_normal = 0.0;
    bool has_cached = false;
  };

  explicit Rng(std::uint64_t seed = 1) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t z = seed;
    for (auto& w : st_.s) w = splitmix64(z);
    st_.has_cached = false;
  }

  std::uint64_t next() {
    auto& s = st_.s;
    const std::uint64_t result = rotl(s[0] + s[3], 23) + s[0];
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }

  // Uniform on [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform on (0, 1]: safe under log().
  double uniform_pos() { return static_cast<double>((next() >> 11) + 1) * 0x1.0p-53; }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias < n / 2^64).
  std::uint64_t below(std::uint64_t n) {
    __extension__ using u128 = unsigned __int128;
    return static_cast<std::uint64_t>((static_cast<u128>(next()) * n) >> 64);
  }
  // Uniform integers in [0, n) and [0, m) from the two 32-bit halves of one draw, n, m ≤ 2³²
  // (multiply-shift: each value's probability within a relative n/2³² of 1/n).
  std::array<std::uint64_t, 2> two_below(std::uint64_t n, std::uint64_t m) {
    const std::uint64_t r = next();
    return {((r & 0xffffffffu) * n) >> 32, ((r >> 32) * m) >> 32};
  }
  // Standard normal deviate (Box–Muller; the second deviate is cached).
  double normal() {
    if (st_.has_cached) {
      st_.has_cached = false;
      return st_.cached_normal;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform_pos()));
    const double phi = 2.0 * std::numbers::pi * uniform();
    st_.cached_normal = r * std::sin(phi);
    st_.has_cached = true;
    return r * std::cos(phi);
  }

  const State& state() const { return st_; }
  void set_state(const State& s) { st_ = s; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& z) {
    std::uint64_t r = (z += 0x9e3779b97f4a7c15ULL);
    r = (r ^ (r >> 30)) * 0xbf58476d1ce4e5b9ULL;
    r = (r ^ (r >> 27)) * 0x94d049bb133111ebULL;
    return r ^ (r >> 31);
  }
  State st_;
};

}  // namespace granval::sim
