// SPDX-License-Identifier: Apache-2.0
// Column and row offsets from robust line profiles counted over differing views (line_profile.hpp).
#include "engine/line_profile.hpp"

#include <algorithm>
#include <cmath>

#include "engine/rival_filters.hpp"

namespace irnuc::detail {

void LineProfile::resize(int n) {
  lines = n;
  for (auto* v : {&sum, &se2, &sq, &msum, &mse2, &msq, &value, &work})
    v->assign(static_cast<std::size_t>(n), 0.0f);
  count = 0;
  evidence = 0;
}

void LineProfile::clear() {
  for (auto* v : {&sum, &se2, &sq, &msum, &mse2, &msq, &value})
    std::fill(v->begin(), v->end(), 0.0f);
  count = 0;
  evidence = 0;
}

void LineProfile::add(const float* mean, const float* mean_se, const float* med,
                      const float* med_se, double memory) {
  if (count >= memory) {
    const float f = static_cast<float>((memory - 1.0) / memory);
    for (auto* v : {&sum, &se2, &sq, &msum, &mse2, &msq})
      for (float& x : *v) x *= f;
    count = memory - 1.0;
  }
  for (int i = 0; i < lines; ++i) {
    sum[i] += mean[i];
    se2[i] += mean_se[i] * mean_se[i];
    sq[i] += mean[i] * mean[i];
    msum[i] += med[i];
    mse2[i] += med_se[i] * med_se[i];
    msq[i] += med[i] * med[i];
  }
  count += 1.0;
}

namespace {

// A line's mean over n frames and its error: the larger of one frame's error (a scene that
// never changes) and the frames' spread over their number (what does change).
void mean_and_error(float s, float e2, float q, float n, float& mu, float& err2) {
  mu = s / n;
  const float spread = std::max(q / n - mu * mu, 0.0f) * n / (n - 1.0f);
  err2 = std::max(e2 / n, spread / n);
}

// 1.4826 · the MAD of v (reordered), the robust std of a normal sample.
float robust_spread(std::vector<float>& v) {
  const float m = median_inplace(v.data(), v.size());
  for (float& x : v) x = std::fabs(x - m);
  return 1.4826f * median_inplace(v.data(), v.size());
}

}  // namespace

double LineProfile::estimate(int min_count, double threshold) {
  evidence = 0;
  const auto n = static_cast<float>(count);
  if (!(count >= std::max(min_count, 2)) || lines < 2) {
    std::fill(value.begin(), value.end(), 0.0f);
    return 0;
  }
  const auto L = static_cast<std::size_t>(lines);
  // The evidence, from the medians: how far the lines' profile spreads beyond its own error,
  // both robustly (1.4826 · MAD over the lines against the median error), so that a few scene
  // lines far out (a pole spanning the frame, a test card's bar edges) are no evidence.
  for (std::size_t i = 0; i < L; ++i)
    mean_and_error(msum[i], mse2[i], msq[i], n, work[i], value[i]);
  const float err = median_inplace(value.data(), L);
  const float spread = robust_spread(work);
  evidence = err > 0 ? spread / std::sqrt(err) : 0.0;
  const float g = static_cast<float>(std::clamp((evidence - threshold) / 2.0, 0.0, 1.0));
  for (std::size_t i = 0; i < L; ++i) {
    float mu, err2;
    mean_and_error(sum[i], se2[i], sq[i], n, mu, err2);
    // A positive-part shrinkage: an offset within twice its error of zero is no evidence.
    value[i] = mu * mu > 0 ? mu * std::max(0.0f, 1.0f - 4.0f * err2 / (mu * mu)) : 0.0f;
    work[i] = value[i];
  }
  // A line far beyond the spread of the others is no offset of the same pattern (a scene line
  // in a camera that also has one): weight 1 within 6 robust std, 0 beyond 9.
  const float sd = robust_spread(work);
  double mean = 0;
  for (float& p : value) {
    const float keep =
        sd > 0 ? std::clamp((9.0f * sd - std::fabs(p)) / (3.0f * sd), 0.0f, 1.0f) : 1.0f;
    p *= g * keep;
    mean += p;
  }
  mean /= lines;
  double ss = 0;
  for (float& p : value) {
    p -= static_cast<float>(mean);
    ss += static_cast<double>(p) * p;
  }
  return std::sqrt(ss / lines);
}

int line_samples_count(int w, int h, bool columns, int step) {
  return columns ? (h + step - 1) / step : (w + step - 1) / step;
}

void line_samples(const float* y, int w, int h, bool columns, int r, int step, float* out,
                  std::vector<double>& acc) {
  const std::size_t W = static_cast<std::size_t>(w);
  const auto count = static_cast<std::size_t>(line_samples_count(w, h, columns, step));
  // Sums in double: a 2^36 DN level over thousands of pixels keeps its precision.
  acc.resize(W + 1);
  if (columns) {
    // Only the sampled rows: the box mean across columns from prefix sums along the row,
    // written column-major so that each column's samples are contiguous for its medians.
    for (int yy = 0, j = 0; yy < h; yy += step, ++j) {
      const float* row = y + static_cast<std::size_t>(yy) * W;
      acc[0] = 0;
      for (int x = 0; x < w; ++x) acc[x + 1] = acc[x] + row[x];
      for (int x = 0; x < w; ++x) {
        const int a = std::max(x - r, 0), b = std::min(x + r, w - 1);
        out[static_cast<std::size_t>(x) * count + j] =
            row[x] - static_cast<float>((acc[b + 1] - acc[a]) / (b - a + 1));
      }
    }
    return;
  }
  // Rows: a running sum of whole rows over the window [yy − r, yy + r].
  std::fill(acc.begin(), acc.end(), 0.0);
  int lo = 0, hi = -1;  // rows in acc
  for (int yy = 0; yy < h; ++yy) {
    const int a = std::max(yy - r, 0), b = std::min(yy + r, h - 1);
    while (hi < b) {
      ++hi;
      const float* row = y + static_cast<std::size_t>(hi) * W;
      for (int x = 0; x < w; ++x) acc[x] += row[x];
    }
    while (lo < a) {
      const float* row = y + static_cast<std::size_t>(lo) * W;
      for (int x = 0; x < w; ++x) acc[x] -= row[x];
      ++lo;
    }
    const double inv = 1.0 / (b - a + 1);
    const float* row = y + static_cast<std::size_t>(yy) * W;
    float* o = out + static_cast<std::size_t>(yy) * count;
    for (int x = 0, k = 0; x < w; x += step, ++k) o[k] = row[x] - static_cast<float>(acc[x] * inv);
  }
}

void line_medians(const float* samples, int count, int i0, int i1, std::vector<float>& tmp,
                  const hwy::Sorter& sort, float* med, float* scale, float* se) {
  const auto n = static_cast<std::size_t>(count);
  for (int i = i0; i < i1; ++i) {
    const float* v = samples + static_cast<std::size_t>(i) * n;
    float m = 0, mad = 0;
    if (n > 0) {
      tmp.assign(v, v + n);
      sort(tmp.data(), n, hwy::SortAscending());
      sorted_median_mad(tmp.data(), n, m, mad);
    }
    const float s = 1.4826f * mad;
    med[i] = m;
    scale[i] = s;
    // Floored so that a constant line is not infinitely certain.
    se[i] = std::max(1.2533f * s / std::sqrt(static_cast<float>(n)), 1e-3f);
  }
}

void line_clipped_means(const float* samples, int count, int i0, int i1, const float* med,
                        const float* scale, float floor, float* cmean, float* cse) {
  const auto n = static_cast<std::size_t>(count);
  for (int i = i0; i < i1; ++i) {
    const float* v = samples + static_cast<std::size_t>(i) * n;
    const float s = std::max(scale[i], floor), lo = med[i] - 2.5f * s, hi = med[i] + 2.5f * s;
    double t = 0;
    for (std::size_t k = 0; k < n; ++k) t += std::clamp(v[k], lo, hi);
    cmean[i] = static_cast<float>(t / static_cast<double>(n));
    cse[i] = std::max(1.2533f * s / std::sqrt(static_cast<float>(n)), 1e-3f);
  }
}

float line_scale_floor(const float* scale, int lines, std::vector<float>& tmp) {
  tmp.assign(scale, scale + lines);
  return median_inplace(tmp.data(), tmp.size());
}

void measure_line_profile(const float* y, int w, int h, bool columns, int r, int step,
                          float* samples, std::vector<float>& tmp, std::vector<double>& acc,
                          float* med, float* se, float* scale, float* cmean, float* cse) {
  const int lines = columns ? w : h, count = line_samples_count(w, h, columns, step);
  line_samples(y, w, h, columns, r, step, samples, acc);
  const hwy::Sorter sort;
  line_medians(samples, count, 0, lines, tmp, sort, med, scale, se);
  const float floor = line_scale_floor(scale, lines, tmp);
  line_clipped_means(samples, count, 0, lines, med, scale, floor, cmean, cse);
}

}  // namespace irnuc::detail
