// SPDX-License-Identifier: Apache-2.0
// The bad-pixel stage of Corrector::process: non-finite samples and mapped pixels are filled
// from valid neighbours before the method's step, learn nothing, and take their output from
// valid output neighbours.
#include "badpix/bad_pixels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "irnuc/error.hpp"

namespace irnuc::detail {

bool any_nonfinite(ConstView<float> in) noexcept {
  for (int y = 0; y < in.height; ++y) {
    const float* row = in.row(y);
    // All exponent bits set is NaN or ±Inf; OR-ing the test over a row keeps the loop free of
    // early exits so it vectorises.
    std::uint32_t acc = 0;
    for (int x = 0; x < in.width; ++x) {
      std::uint32_t u;
      std::memcpy(&u, row + x, sizeof u);
      acc |= static_cast<std::uint32_t>((u & 0x7f800000u) == 0x7f800000u);
    }
    if (acc) return true;
  }
  return false;
}

double fill_from_neighbours(float* v, std::ptrdiff_t stride, int w, int h, const std::uint8_t* bad,
                            const std::int32_t* list, std::size_t n, float fallback, double* isum,
                            std::int32_t* icnt) noexcept {
  const std::size_t iw = static_cast<std::size_t>(w) + 1;
  std::fill(isum, isum + iw, 0.0);
  std::fill(icnt, icnt + iw, 0);
  for (int y = 0; y < h; ++y) {
    const float* row = v + y * stride;
    const std::uint8_t* b = bad + static_cast<std::size_t>(y) * w;
    double* s1 = isum + (static_cast<std::size_t>(y) + 1) * iw;
    const double* s0 = s1 - iw;
    std::int32_t* c1 = icnt + (static_cast<std::size_t>(y) + 1) * iw;
    const std::int32_t* c0 = c1 - iw;
    s1[0] = 0;
    c1[0] = 0;
    double rs = 0;
    std::int32_t rc = 0;
    for (int x = 0; x < w; ++x) {
      const bool ok = !b[x] && std::isfinite(row[x]);
      rs += ok ? static_cast<double>(row[x]) : 0.0;
      rc += ok ? 1 : 0;
      s1[x + 1] = s0[x + 1] + rs;
      c1[x + 1] = c0[x + 1] + rc;
    }
  }
  const std::size_t last = static_cast<std::size_t>(h) * iw + static_cast<std::size_t>(w);
  const double mean = icnt[last] > 0 ? isum[last] / icnt[last] : static_cast<double>(fallback);
  const int span = std::max(w, h);
  for (std::size_t k = 0; k < n; ++k) {
    const int x = list[k] % w, y = list[k] / w;
    double fill = mean;
    for (int r = 1;; r *= 2) {
      const std::size_t x0 = static_cast<std::size_t>(std::max(0, x - r));
      const std::size_t x1 = static_cast<std::size_t>(std::min(w - 1, x + r)) + 1;
      const std::size_t y0 = static_cast<std::size_t>(std::max(0, y - r));
      const std::size_t y1 = static_cast<std::size_t>(std::min(h - 1, y + r)) + 1;
      const std::int32_t cnt =
          icnt[y1 * iw + x1] - icnt[y0 * iw + x1] - icnt[y1 * iw + x0] + icnt[y0 * iw + x0];
      if (cnt > 0) {
        fill = (isum[y1 * iw + x1] - isum[y0 * iw + x1] - isum[y1 * iw + x0] + isum[y0 * iw + x0]) /
               cnt;
        break;
      }
      if (r >= span) break;
    }
    v[static_cast<std::ptrdiff_t>(y) * stride + x] = static_cast<float>(fill);
  }
  return mean;
}

BadPixelStage::BadPixelStage(int width, int height, const LearntPlanes& planes)
    : w_(width), h_(height) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  save_f_.assign(static_cast<std::size_t>(planes.nf) * n, 0.0f);
  save_d_.assign(static_cast<std::size_t>(planes.nd) * n, 0.0);
  const std::size_t ni =
      (static_cast<std::size_t>(width) + 1) * (static_cast<std::size_t>(height) + 1);
  map_.assign(n, 0);
  bad_.assign(n, 0);
  list_.assign(n, 0);
  y_.assign(n, 0.0f);
  isum_.assign(ni, 0.0);
  icnt_.assign(ni, 0);
}

long long BadPixelStage::set_map(ConstView<std::uint8_t> map) {
  if (map.empty()) {
    std::fill(map_.begin(), map_.end(), std::uint8_t{0});
    mapped_ = 0;
    return 0;
  }
  if (map.width != w_ || map.height != h_)
    throw InvalidArgument("bad-pixel map is " + std::to_string(map.width) + "x" +
                          std::to_string(map.height) + ", the corrector was built for " +
                          std::to_string(w_) + "x" + std::to_string(h_));
  long long n = 0;
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x) {
      const std::uint8_t b = map(x, y) ? 1 : 0;
      map_[static_cast<std::size_t>(y) * w_ + x] = b;
      n += b;
    }
  mapped_ = n;
  return n;
}

long long BadPixelStage::run(CorrectorBase& c, AnyConstView in, FrameView<float> out) {
  const int w = w_, h = h_;
  const std::size_t npx = static_cast<std::size_t>(w) * h;
  // The bad set: mapped pixels and non-finite samples.
  std::copy(map_.begin(), map_.end(), bad_.begin());
  if (in.type == PixelType::f32) {
    const ConstView<float> f = in.as<float>();
    for (int y = 0; y < h; ++y) {
      const float* row = f.row(y);
      std::uint8_t* b = bad_.data() + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) b[x] |= static_cast<std::uint8_t>(!std::isfinite(row[x]));
    }
  }
  std::size_t n = 0;
  for (std::size_t i = 0; i < npx; ++i)
    if (bad_[i]) list_[n++] = static_cast<std::int32_t>(i);
  if (n == 0) {
    c.step(in, out);
    return 0;
  }

  // The method sees a copy whose bad samples hold their valid neighbours' mean.
  to_float(in, FrameView<float>(y_.data(), w, h));
  last_mean_ = static_cast<float>(fill_from_neighbours(
      y_.data(), w, w, h, bad_.data(), list_.data(), n, last_mean_, isum_.data(), icnt_.data()));

  // What the method learns at bad pixels is put back after its step.
  // The same planes as when the stage was built: its save buffers are sized for them.
  LearntPlanes lp;
  c.learnt_planes(lp);
  // Before the first frame a method may not have started its state: nothing to keep then, and
  // the first frame's start (x0, P0, the derived parameters) is what the pixels keep.
  const bool keep = c.frames() > 0;
  if (keep) {
    for (int p = 0; p < lp.nf; ++p)
      for (std::size_t k = 0; k < n; ++k) save_f_[p * npx + k] = lp.f[p][list_[k]];
    for (int p = 0; p < lp.nd; ++p)
      for (std::size_t k = 0; k < n; ++k) save_d_[p * npx + k] = lp.d[p][list_[k]];
  }
  c.step(ConstView<float>(y_.data(), w, h), out);
  c.settle();
  if (keep) {
    for (int p = 0; p < lp.nf; ++p)
      for (std::size_t k = 0; k < n; ++k) lp.f[p][list_[k]] = save_f_[p * npx + k];
    for (int p = 0; p < lp.nd; ++p)
      for (std::size_t k = 0; k < n; ++k) lp.d[p][list_[k]] = save_d_[p * npx + k];
  }

  // Their output comes from the valid outputs around them (the filled input where there are
  // none).
  const float fallback = static_cast<float>(last_mean_);
  fill_from_neighbours(out.data, out.stride, w, h, bad_.data(), list_.data(), n, fallback,
                       isum_.data(), icnt_.data());
  return static_cast<long long>(n);
}

}  // namespace irnuc::detail
