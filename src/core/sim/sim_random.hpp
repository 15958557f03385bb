// SPDX-License-Identifier: Apache-2.0
// Internal: the simulator's random streams, a libm-free logarithm, uniform and normal variates.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace irnuc::detail {

// Independent random streams, so that e.g. changing the noise level keeps the same scene and
// the same fixed pattern.
enum Stream : std::uint64_t {
  kWorld = 1,
  kPath = 2,
  kFpn = 3,
  kDrift = 4,
  kNoise = 5,
  kObjects = 6,
  kShake = 7,
  kShading = 8,
  kBands = 9
};

// SplitMix64-finalised seed of random stream `stream` under the user's seed.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream);

// Natural logarithm of a finite x > 0 using only basic IEEE arithmetic (platform-independent).
double log_pos(double x);

// Uniform and normal variates from a std::mt19937_64 (whose output sequence the standard
// fixes); the normal is Marsaglia's polar method.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : mt_(seed) {}
  /// Uniform in the open interval (0, 1).
  double uniform() { return (static_cast<double>(mt_() >> 11) + 0.5) * 0x1p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2 * uniform() - 1;
      v = 2 * uniform() - 1;
      s = u * u + v * v;
    } while (s >= 1 || s == 0);
    const double f = std::sqrt(-2 * log_pos(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  std::mt19937_64 mt_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace irnuc::detail
