// SPDX-License-Identifier: Apache-2.0
// The magnitude check on float32 input that keeps the methods' squares and variances within
// float32 range (issue 21: finite samples near 10^38 turned into NaN output).
#include "framework/input_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "irnuc/error.hpp"

namespace irnuc::detail {

namespace {

std::string num(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", static_cast<double>(v));
  return b;
}

std::uint32_t bits(float f) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

}  // namespace

void check_input_magnitude(ConstView<float> in, const std::string& method, long long frame) {
  const std::uint32_t limit_bits = bits(kMaxInputMagnitude);
  // The largest finite |x| as bits (for non-negative floats the bit order is the value order);
  // NaN and ±Inf (exponent all ones) go to the bad-pixel stage and are left out. No early exit,
  // so the loop vectorises.
  std::uint32_t peak = 0;
  for (int y = 0; y < in.height; ++y) {
    const float* row = in.row(y);
    std::uint32_t m = 0;
    for (int x = 0; x < in.width; ++x) {
      const std::uint32_t u = bits(row[x]) & 0x7fffffffu;
      m = std::max(m, u < 0x7f800000u ? u : 0u);
    }
    peak = std::max(peak, m);
  }
  if (peak != 0 && peak < bits(kMinInputPeak)) {
    float v;
    std::memcpy(&v, &peak, sizeof v);
    throw DataError(method + ": the largest sample magnitude is " + num(v) +
                        ", below the 2^-40 that the methods resolve (their variances underflow); "
                        "scale the input",
                    {"", frame});
  }
  if (peak <= limit_bits) return;
  for (int y = 0; y < in.height; ++y) {
    const float* row = in.row(y);
    for (int x = 0; x < in.width; ++x)
      if (std::isfinite(row[x]) && std::fabs(row[x]) > kMaxInputMagnitude)
        throw DataError(method + ": the sample at (" + std::to_string(x) + ", " +
                            std::to_string(y) + ") is " + num(row[x]) +
                            ", beyond the ±2^32 that the methods process; scale the input",
                        {"", frame});
  }
}

}  // namespace irnuc::detail
