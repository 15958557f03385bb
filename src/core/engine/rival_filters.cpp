// SPDX-License-Identifier: Apache-2.0
// Spatial filters of the rival methods: 4-neighbour mean, box mean and local variance (on the
// window-sum engine), Gaussian.
#include "engine/rival_filters.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include <hwy/highway.h>

#include "engine/gaussian_simd.hpp"
#include "engine/window_sums-inl.hpp"

namespace irnuc::detail {

namespace wsum = HWY_NAMESPACE::wsum;

void four_neighbor_mean(const float* in, float* out, int w, int h) noexcept {
  for (int y = 0; y < h; ++y) {
    const float* row = in + static_cast<std::ptrdiff_t>(y) * w;
    const float* up = y > 0 ? row - w : nullptr;
    const float* dn = y + 1 < h ? row + w : nullptr;
    float* o = out + static_cast<std::ptrdiff_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      float s = 0;
      int n = 0;
      if (x > 0) {
        s += row[x - 1];
        ++n;
      }
      if (x + 1 < w) {
        s += row[x + 1];
        ++n;
      }
      if (up) {
        s += up[x];
        ++n;
      }
      if (dn) {
        s += dn[x];
        ++n;
      }
      // A 1×1 frame has no neighbour: the pixel is its own desired value (zero error).
      o[x] = n ? s / static_cast<float>(n) : row[x];
    }
  }
}

void box_mean_plane(const float* in, float* out, int w, int h, int r, double* colsum) noexcept {
  wsum::RunningFrame(ConstView<float>(in, w, h), r, colsum, nullptr,
                     [&](int y, int rows, auto&& sums) {
                       float* o = out + static_cast<std::ptrdiff_t>(y) * w;
                       sums([&](int x, double s, double, int cols) {
                         o[x] = static_cast<float>(s / (rows * cols));
                       });
                     });
}

namespace {

// One row's step of the columns' running sums, [0, n) from x0: the window of row y from that of
// row y − 1 (p; o may be p), the entering row added and the leaving one subtracted.
void column_step(const float* in, const double* p, double* o, int w, int h, int r, int y, int x0,
                 int n) noexcept {
  const int ya = y + r, ys = y - r - 1;
  const float* a = ya < h ? in + static_cast<std::ptrdiff_t>(ya) * w + x0 : nullptr;
  const float* s = ys >= 0 ? in + static_cast<std::ptrdiff_t>(ys) * w + x0 : nullptr;
  column_sum_step(p, a, s, o, n);
}

}  // namespace

void box_mean_column_seeds(const float* in, double* seeds, int w, int h, int r, int every, int x0,
                           int x1) noexcept {
  // The window-sum engine's order per column: from 0, the rows [0, r] added in turn, then each
  // row the entering one added and the leaving one subtracted. The running sums of a chunk of
  // columns stay in a small buffer (in L1 with the rows they read); only every `every`-th row is
  // stored.
  if (h <= 0 || x0 >= x1 || every <= 0) return;
  constexpr int kChunk = 256;
  double run[kChunk];
  for (int c0 = x0; c0 < x1; c0 += kChunk) {
    const int n = std::min(kChunk, x1 - c0);
    std::fill(run, run + n, 0.0);
    for (int yy = 0; yy <= std::min(r, h - 1); ++yy)
      column_sum_step(run, in + static_cast<std::ptrdiff_t>(yy) * w + c0, nullptr, run, n);
    std::copy(run, run + n, seeds + c0);
    for (int y = 1; y < h; ++y) {
      column_step(in, run, run, w, h, r, y, c0, n);
      if (y % every == 0)
        std::copy(run, run + n, seeds + static_cast<std::ptrdiff_t>(y / every) * w + c0);
    }
  }
}

void box_mean_subtract_band(const float* in, const double* seed, float* out, int w, int h, int r,
                            int y0, int y1, double* cols, double* sums) noexcept {
  if (y0 >= y1) return;
  std::copy(seed, seed + w, cols);
  for (int y = y0 + 1; y < y1; ++y)
    column_step(in, cols + static_cast<std::ptrdiff_t>(y - 1 - y0) * w,
                cols + static_cast<std::ptrdiff_t>(y - y0) * w, w, h, r, y, 0, w);
  // RunningRow's order for each row: four rows' running sums side by side (independent chains
  // of additions), then the quotients (gaussian_simd). A row's sum gains column x + r + 1 while
  // x < w − r − 1 and loses column x − r once x ≥ r: three stretches without a branch.
  double* cnt = sums + 4 * static_cast<std::ptrdiff_t>(w);
  for (int x = 0; x < w; ++x)
    cnt[x] = static_cast<double>(std::min(w - 1, x + r) - std::max(0, x - r) + 1);
  const int head = std::min(w - 1, r);
  const int add_end = std::max(0, w - r - 1);  // x < add_end: column x + r + 1 enters
  const int sub_from = std::min(r, w);         // x ≥ sub_from: column x − r leaves
  auto quotients = [&](int y, const double* s) {
    const int rows = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
    const std::ptrdiff_t o = static_cast<std::ptrdiff_t>(y) * w;
    subtract_quotients(out + o, in + o, s, cnt, static_cast<double>(rows), w);
  };
  int y = y0;
  for (; y + 4 <= y1; y += 4) {
    const double* c0 = cols + static_cast<std::ptrdiff_t>(y - y0) * w;
    const double* c1 = c0 + w;
    const double* c2 = c1 + w;
    const double* c3 = c2 + w;
    double* t0 = sums;
    double* t1 = t0 + w;
    double* t2 = t1 + w;
    double* t3 = t2 + w;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (int x = 0; x <= head; ++x) {
      s0 += c0[x];
      s1 += c1[x];
      s2 += c2[x];
      s3 += c3[x];
    }
    auto step = [&](int x, bool add, bool sub) {
      t0[x] = s0;
      t1[x] = s1;
      t2[x] = s2;
      t3[x] = s3;
      if (add) {
        s0 += c0[x + r + 1];
        s1 += c1[x + r + 1];
        s2 += c2[x + r + 1];
        s3 += c3[x + r + 1];
      }
      if (sub) {
        s0 -= c0[x - r];
        s1 -= c1[x - r];
        s2 -= c2[x - r];
        s3 -= c3[x - r];
      }
    };
    const int m0 = std::min(add_end, sub_from), m1 = std::max(add_end, sub_from);
    for (int x = 0; x < m0; ++x) step(x, true, false);
    if (add_end < sub_from) {
      for (int x = m0; x < m1; ++x) step(x, false, false);
    } else {
      for (int x = m0; x < m1; ++x) step(x, true, true);
    }
    for (int x = m1; x < w; ++x) step(x, false, true);
    for (int j = 0; j < 4; ++j) quotients(y + j, sums + static_cast<std::ptrdiff_t>(j) * w);
  }
  for (; y < y1; ++y) {
    const double* c = cols + static_cast<std::ptrdiff_t>(y - y0) * w;
    double s = 0;
    for (int x = 0; x <= head; ++x) s += c[x];
    for (int x = 0; x < w; ++x) {
      sums[x] = s;
      if (x + r + 1 < w) s += c[x + r + 1];
      if (x - r >= 0) s -= c[x - r];
    }
    quotients(y, sums);
  }
}

std::vector<float> gaussian_taps(double sigma, int r) {
  std::vector<double> g(static_cast<std::size_t>(2 * r + 1));
  double sum = 0;
  for (int i = -r; i <= r; ++i) {
    g[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
    sum += g[static_cast<std::size_t>(i + r)];
  }
  std::vector<float> t(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) t[i] = static_cast<float>(g[i] / sum);
  return t;
}

void gaussian_rows_h(const float* in, float* tmp, int w, int y0, int y1, const float* taps,
                     int r) noexcept {
  // Each output normalised by the taps that fall inside the row. Where the whole window is
  // inside, lanes of x run side by side (gaussian_simd), every pixel still summing its taps in
  // the order the clipped loop does (bit for bit the one-pixel loop).
  float all = 0;
  for (int k = 0; k <= 2 * r; ++k) all += taps[k];
  const int ia = std::min(r, w), ib = std::max(ia, w - r);  // interior [ia, ib)
  for (int y = y0; y < y1; ++y) {
    const float* row = in + static_cast<std::ptrdiff_t>(y) * w;
    float* t = tmp + static_cast<std::ptrdiff_t>(y) * w;
    auto clipped = [&](int x) {
      const int lo = std::max(0, x - r), hi = std::min(w - 1, x + r);
      float s = 0, ws = 0;
      for (int xx = lo; xx <= hi; ++xx) {
        const float g = taps[xx - x + r];
        s += g * row[xx];
        ws += g;
      }
      t[x] = s / ws;
    };
    for (int x = 0; x < ia; ++x) clipped(x);
    for (int x = ib; x < w; ++x) clipped(x);
    if (ib > ia) gaussian_row_interior(row, t, ia, ib, taps, r, all);
  }
}

void gaussian_rows_v(const float* tmp, float* out, int w, int h, int y0, int y1, const float* taps,
                     int r) noexcept {
  // Row-major accumulation keeps the inner loop contiguous; each output row's sums stay in
  // registers (gaussian_simd).
  for (int y = y0; y < y1; ++y) {
    const int lo = std::max(0, y - r), hi = std::min(h - 1, y + r);
    float ws = 0;
    for (int yy = lo; yy <= hi; ++yy) ws += taps[yy - y + r];
    const float inv = 1.0f / ws;
    gaussian_column(tmp, out + static_cast<std::ptrdiff_t>(y) * w, w, lo, hi, taps + (lo - y + r),
                    inv);
  }
}

void gaussian_plane(const float* in, float* out, float* tmp, int w, int h, const float* taps,
                    int r) noexcept {
  gaussian_rows_h(in, tmp, w, 0, h, taps, r);
  gaussian_rows_v(tmp, out, w, h, 0, h, taps, r);
}

void local_variance(const AnyConstView& in, float* var, int r, double* colsum,
                    double* colsq) noexcept {
  with_input(in, [&](auto v) {
    wsum::RunningFrame(v, r, colsum, colsq, [&](int y, int rows, auto&& sums) {
      float* o = var + static_cast<std::ptrdiff_t>(y) * v.width;
      sums([&](int x, double s, double q, int cols) {
        const double n = static_cast<double>(rows) * cols;
        const double mean = s / n;
        o[x] = static_cast<float>(std::max(q / n - mean * mean, 0.0));
      });
    });
  });
}

float median_inplace(float* v, std::size_t n) noexcept {
  if (n == 0) return 0.0f;
  float* mid = v + n / 2;
  std::nth_element(v, mid, v + n);
  return *mid;
}

void sorted_median_mad(const float* s, std::size_t n, float& median, float& mad) noexcept {
  median = mad = 0.0f;
  if (n == 0) return;
  // The deviations grow outward from the median on both sides (a rounded subtraction is
  // monotone), so merging the two sides in order reaches the n/2-th smallest.
  const auto k = static_cast<std::ptrdiff_t>(n / 2), end = static_cast<std::ptrdiff_t>(n);
  const float m = s[k];
  std::ptrdiff_t lo = k - 1, hi = k;
  for (std::ptrdiff_t c = 0; c <= k; ++c) {
    const float dl = lo >= 0 ? std::fabs(s[lo] - m) : std::numeric_limits<float>::infinity();
    const float dh = hi < end ? std::fabs(s[hi] - m) : std::numeric_limits<float>::infinity();
    if (dl < dh) {
      mad = dl;
      --lo;
    } else {
      mad = dh;
      ++hi;
    }
  }
  median = m;
}

}  // namespace irnuc::detail
