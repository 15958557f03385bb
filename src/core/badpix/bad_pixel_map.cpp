// SPDX-License-Identifier: Apache-2.0
// The bad-pixel detector: per-pixel temporal statistics and robust z-scores against the local
// median (include/irnuc/bad_pixels.hpp).
#include <algorithm>
#include <cmath>

#include "irnuc/bad_pixels.hpp"
#include "irnuc/error.hpp"

namespace irnuc {

namespace {

// Median of v over the side×side window around each pixel, clipped at the borders.
std::vector<float> median_filter(const std::vector<float>& v, int w, int h, int side) {
  const int r = side / 2;
  std::vector<float> out(v.size()), buf(static_cast<std::size_t>(side) * side);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::size_t n = 0;
      for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
        for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx)
          buf[n++] = v[static_cast<std::size_t>(yy) * w + xx];
      std::nth_element(buf.begin(), buf.begin() + n / 2, buf.begin() + n);
      out[static_cast<std::size_t>(y) * w + x] = buf[n / 2];
    }
  return out;
}

float median_of(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Robust z-scores of v against its local median: (v − med_w(v)) / (1.4826·MAD of the
// differences), the scale floored at 1e-3 so a noiseless synthetic frame still has one.
std::vector<float> robust_z(const std::vector<float>& v, int w, int h, int side) {
  const std::vector<float> med = median_filter(v, w, h, side);
  std::vector<float> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = v[i] - med[i];
  const float c = median_of(d);
  std::vector<float> a(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) a[i] = std::fabs(d[i] - c);
  const double sigma = std::max(1.4826 * static_cast<double>(median_of(a)), 1e-3);
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = static_cast<float>((d[i] - c) / sigma);
  return d;
}

}  // namespace

BadPixelDetector::BadPixelDetector(int width, int height, bool flat)
    : w_(width), h_(height), flat_(flat) {
  if (width < 1 || height < 1)
    throw InvalidArgument("bad-pixel detector: frame shape " + std::to_string(width) + "x" +
                          std::to_string(height) + " is empty");
  const std::size_t n = static_cast<std::size_t>(width) * height;
  sum_.assign(n, 0.0);
  sq_.assign(n, 0.0);
  jump_.assign(n, 0.0);
  prev_.assign(n, 0.0f);
  res_.assign(n, 0.0f);
  nonfinite_.assign(n, 0);
  row_.assign(n, 0.0f);
}

void BadPixelDetector::add(AnyConstView frame) {
  if (frame.width != w_ || frame.height != h_)
    throw InvalidArgument("bad-pixel detector: frame is " + std::to_string(frame.width) + "x" +
                              std::to_string(frame.height) + ", expected " + std::to_string(w_) +
                              "x" + std::to_string(h_),
                          {"", n_});
  const int w = w_, h = h_;
  float* y = row_.data();
  to_float(frame, FrameView<float>(y, w, h));
  for (std::size_t i = 0; i < row_.size(); ++i) {
    if (!std::isfinite(y[i])) {
      nonfinite_[i] = 1;
      y[i] = 0.0f;
    }
    const double v = y[i];
    sum_[i] += v;
    sq_[i] += v * v;
  }
  // The signal whose jumps betray a blinking pixel: the sample itself on a flat field, else the
  // residual to the 8-neighbour mean, in which the scene (smooth on the scale of a pixel) cancels.
  float* r = res_.data();
  if (flat_) {
    std::copy(y, y + row_.size(), r);
  } else {
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x < w; ++x) {
        double s = 0;
        int c = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yn = yy + dy;
            if ((dx || dy) && xx >= 0 && xx < w && yn >= 0 && yn < h) {
              s += y[static_cast<std::size_t>(yn) * w + xx];
              ++c;
            }
          }
        const std::size_t i = static_cast<std::size_t>(yy) * w + x;
        r[i] = static_cast<float>(c ? y[i] - s / c : 0.0);
      }
  }
  // Frame-to-frame jumps of that signal: the fixed pattern cancels and a slowly moving scene
  // leaves little, while a blinking pixel jumps by its whole step.
  if (n_ > 0)
    for (std::size_t i = 0; i < res_.size(); ++i) {
      const double d = static_cast<double>(r[i]) - prev_[i];
      jump_[i] += d * d;
    }
  std::copy(r, r + res_.size(), prev_.data());
  ++n_;
}

Frame<std::uint8_t> BadPixelDetector::detect(const BadPixelOptions& o) const {
  if (n_ == 0) throw InvalidArgument("bad-pixel detector: no frames were added");
  if (!(o.hot_z > 0) || !(o.dead_z > 0) || !(o.blink_z > 0))
    throw InvalidArgument("bad-pixel detector: the z thresholds must be > 0");
  if (!(o.stuck_fraction >= 0 && o.stuck_fraction < 1))
    throw InvalidArgument("bad-pixel detector: stuck fraction must be in [0, 1)");
  if (!(o.min_std >= 0)) throw InvalidArgument("bad-pixel detector: min std must be >= 0");
  if (!(o.isolation >= 0)) throw InvalidArgument("bad-pixel detector: isolation must be >= 0");
  if (o.window < 3 || o.window > 31 || o.window % 2 == 0)
    throw InvalidArgument("bad-pixel detector: window must be odd, 3..31 (got " +
                          std::to_string(o.window) + ")");
  const int w = w_, h = h_;
  const std::size_t npx = sum_.size();
  const double n = static_cast<double>(n_);
  std::vector<float> mean(npx), sd(npx), blink(npx);
  for (std::size_t i = 0; i < npx; ++i) {
    const double m = sum_[i] / n;
    mean[i] = static_cast<float>(m);
    sd[i] = static_cast<float>(std::sqrt(std::max(0.0, sq_[i] / n - m * m)));
    blink[i] = n_ > 1 ? static_cast<float>(std::sqrt(jump_[i] / (n - 1))) : 0.0f;
  }
  const std::vector<float> zm = robust_z(mean, w, h, o.window);
  const bool temporal = n_ >= 2;
  std::vector<float> zb, msd;
  if (temporal) {
    zb = robust_z(blink, w, h, o.window);
    msd = median_filter(sd, w, h, o.window);
  }
  // In a scene sequence, structure (an edge of the mean image, the path of a moving edge) makes
  // lines and blobs of large z; a defect pixel stands alone: its |z| must be the largest of its
  // 3×3 and exceed `isolation` times the second largest |z| of its 8 neighbours.
  const double iso = flat_ ? 0.0 : o.isolation;
  auto isolated = [&](const std::vector<float>& z, std::size_t i) {
    if (iso <= 0) return true;
    const int x = static_cast<int>(i % static_cast<std::size_t>(w));
    const int y = static_cast<int>(i / static_cast<std::size_t>(w));
    float m1 = 0, m2 = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if ((!dx && !dy) || xx < 0 || xx >= w || yy < 0 || yy >= h) continue;
        const float a = std::fabs(z[static_cast<std::size_t>(yy) * w + xx]);
        if (a > m1) {
          m2 = m1;
          m1 = a;
        } else if (a > m2) {
          m2 = a;
        }
      }
    // A defect is the largest |z| around: its neighbours see a fraction of it through their
    // residual (or the local median) and must not be flagged with it.
    const float a = std::fabs(z[i]);
    return a >= m1 && a > iso * m2;
  };
  // On the outermost ring the neighbour mean is one-sided, so a moving scene's gradient leaves
  // jumps in the residual there (about 2x inside, 3.5x at corners): sequences judge blinking
  // inside the ring only.
  auto inner = [&](std::size_t i) {
    const int x = static_cast<int>(i % static_cast<std::size_t>(w));
    const int y = static_cast<int>(i / static_cast<std::size_t>(w));
    return x > 0 && y > 0 && x < w - 1 && y < h - 1;
  };
  Frame<std::uint8_t> map(w, h);
  for (std::size_t i = 0; i < npx; ++i) {
    BadPixelKind k = BadPixelKind::good;
    const bool stuck = temporal && o.stuck_fraction > 0 && msd[i] >= o.min_std && msd[i] > 0 &&
                       sd[i] < o.stuck_fraction * msd[i];
    if (nonfinite_[i] || (zm[i] < -o.dead_z && isolated(zm, i)) || stuck)
      k = BadPixelKind::dead;
    else if (zm[i] > o.hot_z && isolated(zm, i))
      k = BadPixelKind::hot;
    else if (temporal && zb[i] > o.blink_z && isolated(zb, i) && (flat_ || inner(i)))
      k = BadPixelKind::blinking;
    map.data()[i] = static_cast<std::uint8_t>(k);
  }
  return map;
}

}  // namespace irnuc
