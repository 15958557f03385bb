// SPDX-License-Identifier: Apache-2.0
// The Kalman methods' shared rules: frame-0 scale, temporal noise, probe window, band split.
#include "engine/kalman_rules.hpp"

#include <cmath>
#include <cstdint>
#include <thread>

#include "engine/rival_filters.hpp"

namespace irnuc::detail {

Frame0Scale frame0_scale(const float* y, float* t, float* d, double* colsum, int w, int h,
                         int r) noexcept {
  box_mean_plane(y, t, w, h, r, colsum);
  const std::size_t n = static_cast<std::size_t>(w) * h;
  double tsum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float ti = t[i];
    d[i] = y[i] - ti;
    tsum += ti;
  }
  const float med = median_inplace(d, n);
  for (std::size_t i = 0; i < n; ++i) d[i] = std::fabs(d[i] - med);
  double s = 1.4826 * static_cast<double>(median_inplace(d, n));
  if (!(s > 0.5)) s = 0.5;
  return {s, tsum / static_cast<double>(n)};
}

double temporal_sigma(const float* y1, const float* y0, int w, int h, float* d) noexcept {
  std::size_t j = 0;
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x + 1 < w; ++x) {
      const std::size_t k = static_cast<std::size_t>(yy) * w + x;
      const float d0 = y1[k] - y0[k];
      const float d1 = y1[k + 1] - y0[k + 1];
      if (std::isfinite(d1 - d0)) d[j++] = std::fabs(d1 - d0);
    }
  const double sig = j ? 1.4826 * static_cast<double>(median_inplace(d, j)) / 2.0 : 0.0;
  return std::max(sig, 0.5);
}

WindowSums window_sums(AnyConstView in, int xa, int xb, int ya, int yb) noexcept {
  WindowSums s;
  for (int yy = ya; yy <= yb; ++yy)
    for (int xx = xa; xx <= xb; ++xx) {
      double v = 0;
      switch (in.type) {
        case PixelType::u8: v = in.as<std::uint8_t>()(xx, yy); break;
        case PixelType::u16: v = in.as<std::uint16_t>()(xx, yy); break;
        case PixelType::f32: v = in.as<float>()(xx, yy); break;
      }
      s.sum += v;
      s.sq += v * v;
    }
  s.count = static_cast<double>(xb - xa + 1) * (yb - ya + 1);
  return s;
}

int worker_threads(int threads) noexcept {
  return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

int row_bands(int height, int threads, int radius) noexcept {
  if (threads <= 1) return 1;
  const int min_rows = std::max(16, 2 * radius + 1);
  const int bands = std::clamp(height / min_rows, std::min(threads, height), 4 * threads);
  return std::max(1, std::min(bands, height));
}

}  // namespace irnuc::detail
