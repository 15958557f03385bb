// SPDX-License-Identifier: Apache-2.0
// Coarse-to-fine scale-and-translation registration (see similarity_register.hpp).
#include "engine/similarity_register.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace irnuc::detail {

namespace {

// A level's rows are summed in kFitBands bands, whatever the threads, so that the sums and the
// fit are the same on any pool.
constexpr int kFitBands = 8;

struct Sums {
  double H[3][3] = {}, g[3] = {}, sabs = 0;
  long long used = 0, total = 0;
};

struct LevelFit {
  double a, bx, by, residual, inliers;
  bool ok;
};

// Gauss-Newton at one level, (bx, by) and the centre in this level's pixels. The warp is
// separable (x' depends on x alone, y' on y alone), so each row needs one vertical position.
LevelFit fit_level(const float* p, const float* c, int w, int h, double cx, double cy, double a,
                   double bx, double by, int m, int iters, bool with_scale,
                   ThreadPool* pool) noexcept {
  LevelFit r{a, bx, by, 0, 0, false};
  double clip = std::numeric_limits<double>::infinity();
  const double reach = 0.5 * std::max(w, h);  // a corner's distance from the centre, about
  const int y_lo = std::max(m, 1), y_hi = std::min(h - m, h - 1);
  Sums part[kFitBands];
  // Normal equations of (a, bx, by): J = ∇prev(W(x))·∂W/∂p, with ∇prev(W(x)) ≈ ∇cur(x)/a
  // (cur(x) = prev(W(x)) makes ∇cur = a·∇prev), so only prev is resampled.
  auto band = [&](int b, int) noexcept {
    Sums& q = part[b];
    q = Sums{};
    const int span = std::max(0, y_hi - y_lo);
    const int b0 = y_lo + static_cast<int>(static_cast<long long>(span) * b / kFitBands);
    const int b1 = y_lo + static_cast<int>(static_cast<long long>(span) * (b + 1) / kFitBands);
    double(&H)[3][3] = q.H;
    double(&g)[3] = q.g;
    for (int y = b0; y < b1; ++y) {
      const double yp = cy + a * (y - cy) + by;
      const double fy0 = std::floor(yp);
      if (!(fy0 >= 0 && fy0 + 1 <= h - 1)) continue;
      const int iy = static_cast<int>(fy0);
      const double fy = yp - fy0;
      const float* r0 = p + static_cast<std::size_t>(iy) * w;
      const float* r1 = r0 + w;
      const float* cr = c + static_cast<std::size_t>(y) * w;
      const double ry = y - cy;
      for (int x = std::max(m, 1); x < std::min(w - m, w - 1); ++x) {
        const double xp = cx + a * (x - cx) + bx;
        const double fx0 = std::floor(xp);
        if (!(fx0 >= 0 && fx0 + 1 <= w - 1)) continue;
        ++q.total;
        const int ix = static_cast<int>(fx0);
        const double fx = xp - fx0;
        const double top = r0[ix] + fx * (static_cast<double>(r0[ix + 1]) - r0[ix]);
        const double bot = r1[ix] + fx * (static_cast<double>(r1[ix + 1]) - r1[ix]);
        const double res = static_cast<double>(cr[x]) - (top + fy * (bot - top));
        if (!(std::fabs(res) <= clip)) continue;
        const double gx = 0.5 * (static_cast<double>(cr[x + 1]) - cr[x - 1]) / a;
        const double gy = 0.5 * (static_cast<double>(cr[x + w]) - cr[x - w]) / a;
        const double j[3] = {gx * (x - cx) + gy * ry, gx, gy};
        for (int u = 0; u < 3; ++u) {
          g[u] += j[u] * res;
          for (int v = u; v < 3; ++v) H[u][v] += j[u] * j[v];
        }
        q.sabs += std::fabs(res);
        ++q.used;
      }
    }
  };
  // A pool pays where a level has rows enough (a pool's job costs a few microseconds).
  const bool parallel = pool && static_cast<long long>(w) * (y_hi - y_lo) >= 65536;
  for (int it = 0; it < iters; ++it) {
    if (parallel) {
      pool->run(kFitBands, band);
    } else {
      for (int b = 0; b < kFitBands; ++b) band(b, 0);
    }
    double H[3][3] = {}, g[3] = {}, sabs = 0;
    long long used = 0, total = 0;
    for (const Sums& q : part) {
      for (int u = 0; u < 3; ++u) {
        g[u] += q.g[u];
        for (int v = u; v < 3; ++v) H[u][v] += q.H[u][v];
      }
      sabs += q.sabs;
      used += q.used;
      total += q.total;
    }
    if (used < 16) return r;
    // Mean absolute residual of a Gaussian is 0.80 std; 3 std cuts moving objects.
    const double sd = 1.2533 * sabs / static_cast<double>(used);
    r = {a, bx, by, sd, static_cast<double>(used) / static_cast<double>(total), true};
    clip = 3 * sd;
    double da = 0, dbx, dby;
    const double tr = H[1][1] + H[2][2];
    if (with_scale) {
      // 3x3 symmetric solve by Cramer's rule: the system is small and well scaled per level.
      const double h00 = H[0][0], h01 = H[0][1], h02 = H[0][2], h11 = H[1][1], h12 = H[1][2],
                   h22 = H[2][2];
      const double c00 = h11 * h22 - h12 * h12, c01 = h02 * h12 - h01 * h22,
                   c02 = h01 * h12 - h02 * h11;
      const double det = h00 * c00 + h01 * c01 + h02 * c02;
      if (!(det > 1e-12 * h00 * tr * tr)) {
        r.ok = false;
        return r;
      }
      const double c11 = h00 * h22 - h02 * h02, c12 = h01 * h02 - h00 * h12,
                   c22 = h00 * h11 - h01 * h01;
      da = (c00 * g[0] + c01 * g[1] + c02 * g[2]) / det;
      dbx = (c01 * g[0] + c11 * g[1] + c12 * g[2]) / det;
      dby = (c02 * g[0] + c12 * g[1] + c22 * g[2]) / det;
    } else {
      const double det = H[1][1] * H[2][2] - H[1][2] * H[1][2];
      if (!(det > 1e-12 * tr * tr)) {
        r.ok = false;
        return r;
      }
      dbx = (H[2][2] * g[1] - H[1][2] * g[2]) / det;
      dby = (H[1][1] * g[2] - H[1][2] * g[1]) / det;
    }
    if (!std::isfinite(da) || !std::isfinite(dbx) || !std::isfinite(dby)) return r;
    // A step moves a corner by at most two pixels of this level.
    da = std::clamp(da, -2.0 / reach, 2.0 / reach);
    a += da;
    bx += std::clamp(dbx, -2.0, 2.0);
    by += std::clamp(dby, -2.0, 2.0);
    r.a = a;
    r.bx = bx;
    r.by = by;
    if (std::fabs(da) * reach + std::fabs(dbx) + std::fabs(dby) < 1e-3) break;
  }
  return r;
}

}  // namespace

Similarity register_similarity(const Pyramid& prev, const Pyramid& cur, const Similarity& guess,
                               int coarsest, int finest, int margin, int iters, bool scale,
                               ThreadPool* pool) {
  Similarity s;
  const int top = prev.levels() - 1;
  coarsest = std::clamp(coarsest, 0, top);
  finest = std::clamp(finest, 0, coarsest);
  if (!(guess.a > 0) || !std::isfinite(guess.a) || !std::isfinite(guess.bx) ||
      !std::isfinite(guess.by))
    return s;
  const double w0 = prev.width(0), h0 = prev.height(0);
  double a = guess.a, bx = guess.bx, by = guess.by;
  LevelFit r{};
  for (int l = coarsest; l >= finest; --l) {
    const double k = std::ldexp(1.0, l);
    // Level l's pixel i covers level-0 pixels [k i, k i + k - 1]: x0 = k (x_l + 0.5) - 0.5, so
    // the centre is w0 / (2k) - 0.5 there and a translation is b / k.
    const int m = std::max(1, static_cast<int>(std::ceil(margin / k)));
    r = fit_level(prev.data(l), cur.data(l), prev.width(l), prev.height(l), w0 / (2 * k) - 0.5,
                  h0 / (2 * k) - 0.5, a, bx / k, by / k, m, iters, scale, pool);
    if (!r.ok) return s;
    a = r.a;
    bx = r.bx * k;
    by = r.by * k;
  }
  s.a = a;
  s.bx = bx;
  s.by = by;
  s.residual = r.residual;
  s.inliers = r.inliers;
  s.valid = std::isfinite(a) && std::isfinite(bx) && std::isfinite(by) && a > 0;
  return s;
}

}  // namespace irnuc::detail
