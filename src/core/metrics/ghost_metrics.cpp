// SPDX-License-Identifier: Apache-2.0
// Ghosting metrics of simulated sequences: the masked mean error and the ghost excess.
#include "irnuc/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "irnuc/error.hpp"

namespace irnuc {

double region_abs_error(ConstView<float> truth, ConstView<float> corrected,
                        ConstView<std::uint8_t> mask) {
  if (truth.width != corrected.width || truth.height != corrected.height ||
      truth.width != mask.width || truth.height != mask.height)
    throw InvalidArgument("region_abs_error: truth, corrected and mask shapes differ");
  double s = 0;
  long long n = 0;
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (mask(x, y)) {
        s += std::fabs(static_cast<double>(corrected(x, y)) - truth(x, y));
        ++n;
      }
  return n ? s / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

double ghost_excess(std::span<const double> region_error, const GhostInfo& info, long long window) {
  if (window < 1) throw InvalidArgument("ghost_excess: window must be >= 1");
  const long long n = static_cast<long long>(region_error.size());
  auto mean = [&](long long a, long long b, const char* what) {
    a = std::max(a, 0LL);
    b = std::min(b, n);
    if (a >= b)
      throw InvalidArgument(std::string("ghost_excess: no frames ") + what + " (have " +
                            std::to_string(n) + " frames)");
    double s = 0;
    for (long long i = a; i < b; ++i) s += region_error[static_cast<std::size_t>(i)];
    return s / static_cast<double>(b - a);
  };
  const double after = mean(info.leave, info.leave + window, "after the object left");
  const double before = mean(info.stare_start - window, info.stare_start, "before the stare");
  return after - before;
}

}  // namespace irnuc
