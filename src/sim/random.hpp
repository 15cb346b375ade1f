#pragma once
// Counter-based random numbers: a value is a pure function of (seed, stream, index), so a frame renders the same
// whatever thread renders it and in whatever order. splitmix64 finalizer as the mixing function.
#include <cmath>
#include <cstdint>

namespace ilslam::sim {

inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline std::uint64_t hash3(std::uint64_t a, std::uint64_t b, std::uint64_t c) { return mix64(a ^ mix64(b ^ mix64(c))); }

// Uniform in [0, 1).
inline double uniform01(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

// Standard normal from two hashed uniforms (Box-Muller).
inline double normal01(std::uint64_t h) {
  const double u1 = uniform01(mix64(h)) + 1e-300, u2 = uniform01(mix64(h ^ 0xA5A5A5A5A5A5A5A5ull));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// Standard normal by table look-up: much cheaper than normal01 for per-pixel sensor noise (65536 fixed samples
// from the inverse normal CDF at evenly spaced quantiles, so the table is exactly symmetric and deterministic).
float normalFast(std::uint64_t h);

// A small sequential generator for building scenes and paths (deterministic from its seed).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(mix64(seed)) {}
  double uniform() { return uniform01(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() { return normal01(next()); }
  int integer(int lo, int hi_inclusive) {
    return lo + static_cast<int>(uniform() * (hi_inclusive - lo + 1)) % (hi_inclusive - lo + 1);
  }
  std::uint64_t next() { return state_ = mix64(state_); }

 private:
  std::uint64_t state_;
};

}  // namespace ilslam::sim
