// SPDX-License-Identifier: Apache-2.0
// The registered-pair Kalman step of `kalman-mr` (see mr_update.hpp).
#include "engine/mr_update.hpp"

#include <algorithm>
#include <cmath>

namespace irnuc::detail {

void pair_correct(const float* y, const PairState& s, float* x, std::size_t n) noexcept {
  const float c = static_cast<float>(s.c);
  for (std::size_t i = 0; i < n; ++i) x[i] = c + s.g[i] * (y[i] - c) + s.o[i];
}

namespace {

inline double hph(double h, double pgg, double pgo, double poo) noexcept {
  return h * h * pgg + 2 * h * pgo + poo;
}

}  // namespace

PairStats pair_update(const float* y_prev, const float* y_cur, const float* x_prev,
                      const float* x_cur, PairState& s, int w, int h, double dx, double dy,
                      const PairParams& p, float* nu, float* ivf) noexcept {
  PairStats st;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::fill(nu, nu + n, 0.0f);
  std::fill(ivf, ivf + n, 0.0f);
  const double fx0 = std::floor(dx), fy0 = std::floor(dy);
  const int nx = static_cast<int>(fx0), ny = static_cast<int>(fy0);
  const double fx = dx - fx0, fy = dy - fy0;
  const double wt[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  const double w2sum = wt[0] * wt[0] + wt[1] * wt[1] + wt[2] * wt[2] + wt[3] * wt[3];
  const int m = std::max(1, p.margin);
  // i and its match's 2×2 block both at least m from the border.
  const int x0 = std::max(m, m - nx), x1 = std::min(w - m, w - m - 1 - nx);
  const int y0 = std::max(m, m - ny), y1 = std::min(h - m, h - m - 1 - ny);
  if (x1 <= x0 || y1 <= y0) return st;
  const double c = s.c, tau2 = p.outlier * p.outlier;
  const std::ptrdiff_t off[4] = {0, 1, w, static_cast<std::ptrdiff_t>(w) + 1};
  double sum_sq = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const std::size_t j0 = static_cast<std::size_t>(y + ny) * w + (x + nx);
      double xh = 0, fj = 0;
      for (int q = 0; q < 4; ++q) {
        const std::size_t j = j0 + off[q];
        xh += wt[q] * x_prev[j];
        fj += wt[q] * wt[q] * hph(y_prev[j] - c, s.pgg[j], s.pgo[j], s.poo[j]);
      }
      const double e = x_cur[i] - xh;
      const double gx = 0.5 * (static_cast<double>(x_cur[i + 1]) - x_cur[i - 1]);
      const double gy = 0.5 * (static_cast<double>(x_cur[i + w]) - x_cur[i - w]);
      const double f = hph(y_cur[i] - c, s.pgg[i], s.pgo[i], s.poo[i]) + fj + p.r0 * w2sum + p.r0 +
                       p.edge_weight * (gx * gx + gy * gy);
      if (e * e > tau2 * f) {
        ++st.outliers;
        continue;
      }
      nu[i] = static_cast<float>(e / f);
      ivf[i] = static_cast<float>(1 / f);
      sum_sq += e * e;
      ++st.used;
    }
  if (st.used == 0) return st;
  st.mean_sq = sum_sq / static_cast<double>(st.used);
  // Second pass, per detector p: its own pair (as i) and the pairs whose match covers it (as
  // j, the pixels i = p − n − q with weight wt[q]).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      double s1 = 0, s2 = 0;
      for (int q = 0; q < 4; ++q) {
        const int ix = x - nx - (q & 1), iy = y - ny - (q >> 1);
        if (ix < x0 || ix >= x1 || iy < y0 || iy >= y1) continue;
        const std::size_t k = static_cast<std::size_t>(iy) * w + ix;
        s1 += wt[q] * nu[k];
        s2 += wt[q] * wt[q] * ivf[k];
      }
      const double own_nu = nu[i], own_ivf = ivf[i];
      if (s2 == 0 && own_ivf == 0) continue;
      const double pgg = s.pgg[i], pgo = s.pgo[i], poo = s.poo[i];
      // As j (previous frame's detector): H = [y_prev − c, 1]; as i: H = [y_cur − c, 1].
      const double hp = y_prev[i] - c, hc = y_cur[i] - c;
      const double ujg = pgg * hp + pgo, ujo = pgo * hp + poo;
      const double uig = pgg * hc + pgo, uio = pgo * hc + poo;
      s.g[i] = static_cast<float>(s.g[i] + ujg * s1 - uig * own_nu);
      s.o[i] = static_cast<float>(s.o[i] + ujo * s1 - uio * own_nu);
      double ngg = pgg - ujg * ujg * s2 - uig * uig * own_ivf;
      double ngo = pgo - ujg * ujo * s2 - uig * uio * own_ivf;
      double noo = poo - ujo * ujo * s2 - uio * uio * own_ivf;
      // Two decrements of one covariance can overshoot; keep it positive definite.
      ngg = std::max(ngg, 0.01 * pgg);
      noo = std::max(noo, 0.01 * poo);
      const double lim = 0.99 * std::sqrt(ngg * noo);
      ngo = std::clamp(ngo, -lim, lim);
      s.pgg[i] = static_cast<float>(ngg);
      s.pgo[i] = static_cast<float>(ngo);
      s.poo[i] = static_cast<float>(noo);
    }
  // Pair consistency cannot see a common change of every gain (a contrast change about c) or
  // of every offset, so noise would random-walk them: pin the mean gain to 1, the mean offset
  // to 0 (the output keeps the level and contrast of the average detector).
  double sg = 0, so = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s.pgg[i] = static_cast<float>(s.pgg[i] + p.q_gain);
    s.poo[i] = static_cast<float>(s.poo[i] + p.q_offset);
    sg += s.g[i];
    so += s.o[i];
  }
  const float dg = static_cast<float>(sg / static_cast<double>(n) - 1);
  const float dO = static_cast<float>(so / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    s.g[i] -= dg;
    s.o[i] -= dO;
  }
  return st;
}

}  // namespace irnuc::detail
