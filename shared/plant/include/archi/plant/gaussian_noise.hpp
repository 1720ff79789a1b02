#pragma once
// A seeded, deterministic source of standard normal numbers for the simulated sensors:
// splitmix64 (Steele, Lea, Flood 2014) for uniform 64-bit words, Box–Muller for the normal
// pairs. The same seed gives the same numbers on every platform and standard library (which
// std::normal_distribution does not promise). No allocation: real-time safe.
#include <cmath>
#include <cstdint>

namespace archi {

class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : state_(seed) {}

  /// The next number of a standard normal sequence (mean 0, standard deviation 1).
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1], so that log(u1) is finite; u2 in [0, 1).
    const double u1 = (static_cast<double>(word() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(word() >> 11) * 0x1.0p-53;
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * 3.14159265358979323846 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::uint64_t word() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace archi
