// Deterministic random streams for the search layer. Every stream is keyed by hashing
// (seed, cell, member, generation) with splitmix64, never by thread id or time, and draws come
// from our own distributions (uniform from 53 bits, normal by Box-Muller), so a seed means the
// same numbers on every machine, compiler and thread count.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace synergy::search {

/// One splitmix64 step (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Key of the stream for (seed, cell, member, generation): hashes chained so that neighbouring
/// indices give unrelated streams.
inline std::uint64_t stream_key(std::uint64_t seed, std::uint64_t cell, std::uint64_t member,
                                std::uint64_t generation) {
  std::uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ cell);
  h = splitmix64(h ^ member);
  return splitmix64(h ^ generation);
}

/// A small counter-based generator: the i-th draw is splitmix64(key + i·γ).
class Rng {
 public:
  explicit Rng(std::uint64_t key) : state_(key) {}
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal by the Box-Muller transform (the second variate is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace synergy::search
