#pragma once
// A small, portable random generator (splitmix64 seeding + xoshiro256**) and
// the few distributions the simulator needs. Written out rather than taken
// from <random> because the standard distributions are implementation
// defined: "same seed, same bytes" must not depend on the C++ library.
#include <cmath>
#include <cstdint>

namespace skywatch::sim {

inline std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  // `stream` separates independent sequences from one seed (one per object,
  // per camera, ...), so that adding noise somewhere does not change a path.
  explicit Rng(std::uint64_t seed = 1, std::uint64_t stream = 0) {
    std::uint64_t s = seed ^ (0xD1B54A32D192ED03ull * (stream + 1));
    for (auto& w : s_) w = SplitMix64(&s);
  }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal (Box-Muller, one value per call).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Poisson by inversion (small means only, as used here).
  int Poisson(double mean) {
    if (!(mean > 0)) return 0;
    const double l = std::exp(-mean);
    int k = 0;
    double p = Uniform();
    while (p > l && k < 10000) {
      p *= Uniform();
      ++k;
    }
    return k;
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace skywatch::sim
