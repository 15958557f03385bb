// SPDX-License-Identifier: Apache-2.0
// Column and row offsets from robust line profiles counted over differing views (line_profile.hpp).
#include "engine/line_profile.hpp"

#include <algorithm>
#include <cmath>

#include "engine/rival_filters.hpp"

namespace irnuc::detail {

void LineProfile::resize(int n) {
  lines = n;
  views.assign(static_cast<std::size_t>(n) * kViews, 0.0f);
  for (auto* v : {&sum, &se2, &sq, &count, &value}) v->assign(static_cast<std::size_t>(n), 0.0f);
}

void LineProfile::clear() {
  for (auto* v : {&views, &sum, &se2, &sq, &count, &value}) std::fill(v->begin(), v->end(), 0.0f);
}

void LineProfile::count_views(const float* med, const float* se, double memory, float distinct,
                              bool moved) {
  const float keep = static_cast<float>(memory);
  for (int i = 0; i < lines; ++i) {
    float* v = views.data() + static_cast<std::size_t>(i) * kViews;
    const float m = med[i], s = se[i];
    int seen = static_cast<int>(std::min(count[i], static_cast<float>(kViews)));
    bool fresh = true;
    if (moved) seen = 0;
    if (!moved && !(distinct > 0)) continue;
    for (int k = 0; k < seen; ++k) fresh = fresh && std::fabs(m - v[k]) > distinct * s;
    if (!fresh) continue;
    // The oldest remembered view makes room; the counted sums forget geometrically past
    // `memory` views, so an offset that drifts is followed.
    v[static_cast<std::size_t>(std::fmod(count[i], static_cast<float>(kViews)))] = m;
    if (count[i] >= keep) {
      const float f = (keep - 1.0f) / keep;
      sum[i] *= f;
      se2[i] *= f;
      sq[i] *= f;
      count[i] = keep - 1.0f;
    }
    sum[i] += m;
    se2[i] += s * s;
    sq[i] += m * m;
    count[i] += 1.0f;
  }
}

double LineProfile::estimate(int min_views) {
  double mean = 0;
  for (int i = 0; i < lines; ++i) {
    float p = 0;
    if (count[i] >= static_cast<float>(min_views)) {
      const float n = count[i], mu = sum[i] / n;
      // The error of a mean over n views: each view's scene part is at least as uncertain
      // as its median and as the views' spread about their mean (the scene's own structure
      // along the line, which the median's error does not see). A positive-part shrinkage:
      // an estimate within twice its error of zero is no evidence.
      const float spread = std::max(sq[i] / n - mu * mu, 0.0f) * n / (n - 1.0f);
      const float err2 = std::max(se2[i] / n, spread) / n;
      p = mu * mu > 0 ? mu * std::max(0.0f, 1.0f - 4.0f * err2 / (mu * mu)) : 0.0f;
    }
    value[static_cast<std::size_t>(i)] = p;
    mean += p;
  }
  mean /= std::max(lines, 1);
  double ss = 0;
  for (float& p : value) {
    p -= static_cast<float>(mean);
    ss += static_cast<double>(p) * p;
  }
  return std::sqrt(ss / std::max(lines, 1));
}

namespace {

// Median and its standard error (1.2533 · 1.4826 · MAD / √n) of t, reordered.
void median_se(std::vector<float>& t, float& med, float& se) {
  const std::size_t n = t.size();
  med = median_inplace(t.data(), n);
  for (float& v : t) v = std::fabs(v - med);
  // Floored so that a constant line is no new view at every rounding difference.
  se = std::max(1.8582f * median_inplace(t.data(), n) / std::sqrt(static_cast<float>(n)), 1e-3f);
}

}  // namespace

void measure_line_profile(const float* y, int w, int h, bool columns, int r, int step, float* hp,
                          std::vector<float>& tmp, std::vector<double>& acc, float* med,
                          float* se) {
  const std::size_t W = static_cast<std::size_t>(w);
  // Sums in double: a 2^36 DN level over thousands of pixels keeps its precision.
  acc.resize(W + 1);
  if (columns) {
    // Box mean across columns, along each row, from prefix sums.
    for (int yy = 0; yy < h; ++yy) {
      const float* row = y + static_cast<std::size_t>(yy) * W;
      float* out = hp + static_cast<std::size_t>(yy) * W;
      acc[0] = 0;
      for (int x = 0; x < w; ++x) acc[x + 1] = acc[x] + row[x];
      for (int x = 0; x < w; ++x) {
        const int a = std::max(x - r, 0), b = std::min(x + r, w - 1);
        out[x] = row[x] - static_cast<float>((acc[b + 1] - acc[a]) / (b - a + 1));
      }
    }
    for (int x = 0; x < w; ++x) {
      tmp.clear();
      for (int yy = 0; yy < h; yy += step) tmp.push_back(hp[static_cast<std::size_t>(yy) * W + x]);
      median_se(tmp, med[x], se[x]);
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
    float* out = hp + static_cast<std::size_t>(yy) * W;
    for (int x = 0; x < w; ++x) out[x] = row[x] - static_cast<float>(acc[x] * inv);
  }
  for (int yy = 0; yy < h; ++yy) {
    tmp.clear();
    const float* row = hp + static_cast<std::size_t>(yy) * W;
    for (int x = 0; x < w; x += step) tmp.push_back(row[x]);
    median_se(tmp, med[yy], se[yy]);
  }
}

}  // namespace irnuc::detail
