// SPDX-License-Identifier: Apache-2.0
// The simulator's seeded random streams and platform-independent logarithm.
#include "sim/sim_random.hpp"

namespace irnuc::detail {

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 finaliser: decorrelates nearby seeds before they reach the Mersenne Twister.
  std::uint64_t z = seed + stream * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Natural logarithm of a finite x > 0 from frexp (exact) and the series
// ln m = 2·atanh(z), z = (m−1)/(m+1), |z| ≤ 0.172: only basic IEEE arithmetic, so the result
// does not depend on the platform's libm.
double log_pos(double x) {
  int e = 0;
  double m = std::frexp(x, &e);  // x = m·2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2;
    --e;
  }
  const double z = (m - 1) / (m + 1);
  const double z2 = z * z;
  double s = 1.0 / 25;  // z2^12 / 25 ≈ 4e-21: below double precision of the sum
  for (int k = 11; k >= 0; --k) s = s * z2 + 1.0 / (2 * k + 1);
  return 2 * z * s + e * 0.69314718055994530942;
}

}  // namespace irnuc::detail
