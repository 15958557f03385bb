// SPDX-License-Identifier: Apache-2.0
// Coarse-to-fine global translation registration (see mr_register.hpp).
#include "engine/mr_register.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "engine/mr_register_simd.hpp"

namespace irnuc::detail {

void Pyramid::build(const float* img, int w, int h, int levels, bool keep_full) {
  lv_.resize(static_cast<std::size_t>(levels));
  w_.resize(static_cast<std::size_t>(levels));
  h_.resize(static_cast<std::size_t>(levels));
  if (keep_full || levels == 1)
    lv_[0].assign(img, img + static_cast<std::size_t>(w) * h);
  else
    lv_[0].clear();  // the capacity stays for a later full build
  w_[0] = w;
  h_[0] = h;
  for (int l = 1; l < levels; ++l) {
    const int pw = w_[static_cast<std::size_t>(l - 1)], nw = pw / 2,
              nh = h_[static_cast<std::size_t>(l - 1)] / 2;
    const float* s = l == 1 ? img : lv_[static_cast<std::size_t>(l - 1)].data();
    std::vector<float>& d = lv_[static_cast<std::size_t>(l)];
    d.resize(static_cast<std::size_t>(nw) * nh);
    for (int y = 0; y < nh; ++y) {
      const float* r0 = s + static_cast<std::size_t>(2 * y) * pw;
      const float* r1 = r0 + pw;
      float* o = d.data() + static_cast<std::size_t>(y) * nw;
      for (int x = 0; x < nw; ++x)
        o[x] = 0.25f * (r0[2 * x] + r0[2 * x + 1] + r1[2 * x] + r1[2 * x + 1]);
    }
    w_[static_cast<std::size_t>(l)] = nw;
    h_[static_cast<std::size_t>(l)] = nh;
  }
}

int pyramid_levels(int w, int h) noexcept {
  int l = 1;
  while (l < 6 && std::min(w, h) / 2 >= 40) {
    w /= 2;
    h /= 2;
    ++l;
  }
  return l;
}

namespace {

struct LkResult {
  double dx, dy, se, residual, inliers;
  bool ok;
};

// Gauss-Newton iterations at one level, starting from (dx, dy) in this level's pixels.
LkResult lk_level(const float* p, const float* c, int w, int h, double dx, double dy, int m,
                  int iters) {
  double clip = std::numeric_limits<double>::infinity();
  LkResult r{dx, dy, std::numeric_limits<double>::infinity(), 0, 0, false};
  for (int it = 0; it < iters; ++it) {
    const double fx0 = std::floor(dx), fy0 = std::floor(dy);
    const int nx = static_cast<int>(fx0), ny = static_cast<int>(fy0);
    const double fx = dx - fx0, fy = dy - fy0;
    const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    const int x0 = std::max(m, 1 - nx + 0), x1 = std::min(w - m, w - 1 - nx);
    const int y0 = std::max(m, 1 - ny + 0), y1 = std::min(h - m, h - 1 - ny);
    const int gx0 = std::max(x0, 1), gx1 = std::min(x1, w - 1);
    const int gy0 = std::max(y0, 1), gy1 = std::min(y1, h - 1);
    if (gx1 - gx0 < 4 || gy1 - gy0 < 4) return r;
    const double weights[4] = {w00, w10, w01, w11};
    double sums[6];
    long long used = 0;
    lk_sums(p, c, w, gx0, gx1, gy0, gy1, nx, ny, weights, clip, sums, used);
    const double hxx = sums[0], hxy = sums[1], hyy = sums[2], bx = sums[3], by = sums[4],
                 sabs = sums[5];
    const long long total = static_cast<long long>(gx1 - gx0) * (gy1 - gy0);
    if (used < 16) return r;
    const double det = hxx * hyy - hxy * hxy;
    if (!(det > 0)) return r;
    const double ddx = (hyy * bx - hxy * by) / det, ddy = (hxx * by - hxy * bx) / det;
    // Mean absolute residual of a Gaussian is 0.80 std; 3 std cuts moving objects.
    const double sd = 1.2533 * sabs / static_cast<double>(used);
    clip = 3 * sd;
    const double lmin = 0.5 * (hxx + hyy) - std::sqrt(0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy);
    r = {dx,
         dy,
         lmin > 0 ? sd / std::sqrt(lmin) : std::numeric_limits<double>::infinity(),
         sd,
         static_cast<double>(used) / static_cast<double>(total),
         true};
    if (!std::isfinite(ddx) || !std::isfinite(ddy)) return r;
    dx += std::clamp(ddx, -2.0, 2.0);
    dy += std::clamp(ddy, -2.0, 2.0);
    r.dx = dx;
    r.dy = dy;
    if (std::fabs(ddx) + std::fabs(ddy) < 1e-3) break;
  }
  return r;
}

}  // namespace

Shift register_translation(const Pyramid& prev, const Pyramid& cur, double guess_dx,
                           double guess_dy, int finest, int margin) {
  Shift s;
  const int top = prev.levels() - 1;
  finest = std::clamp(finest, 0, top);
  double scale = std::ldexp(1.0, top);
  const int tw = prev.width(top), th = prev.height(top);
  const int tm = std::max(1, static_cast<int>(std::ceil(margin / scale)));
  const int gx = static_cast<int>(std::lround(guess_dx / scale)),
            gy = static_cast<int>(std::lround(guess_dy / scale));
  double best = std::numeric_limits<double>::infinity();
  int bx = gx, by = gy;
  for (int iy = gy - 3; iy <= gy + 3; ++iy) {
    // The mean absolute difference of cur(x) and prev(x + (ix, iy)) over the common interior.
    double costs[7];
    integer_costs(prev.data(top), cur.data(top), tw, th, gx, iy, tm + 3, costs);
    for (int ix = gx - 3; ix <= gx + 3; ++ix) {
      const double cst = costs[ix - gx + 3];
      if (cst < best) {
        best = cst;
        bx = ix;
        by = iy;
      }
    }
  }
  if (!std::isfinite(best)) return s;
  double dx = bx, dy = by;
  LkResult r{};
  for (int l = top; l >= finest; --l) {
    scale = std::ldexp(1.0, l);
    const int m = std::max(1, static_cast<int>(std::ceil(margin / scale)));
    r = lk_level(prev.data(l), cur.data(l), prev.width(l), prev.height(l), dx, dy, m,
                 l == finest ? 4 : 3);
    if (!r.ok) return s;
    dx = r.dx;
    dy = r.dy;
    if (l > finest) {
      dx *= 2;
      dy *= 2;
    }
  }
  s.dx = dx * scale;
  s.dy = dy * scale;
  s.se = r.se * scale;
  s.residual = r.residual;
  s.inliers = r.inliers;
  s.valid = std::isfinite(s.dx) && std::isfinite(s.dy);
  return s;
}

double translation_spread(const Pyramid& prev, const Pyramid& cur, double dx, double dy, int level,
                          int margin) {
  level = std::clamp(level, 0, prev.levels() - 1);
  const double scale = std::ldexp(1.0, level);
  const int w = prev.width(level), h = prev.height(level);
  const float* p = prev.data(level);
  const float* c = cur.data(level);
  const double ldx = dx / scale, ldy = dy / scale;
  const double fx0 = std::floor(ldx), fy0 = std::floor(ldy);
  const int nx = static_cast<int>(fx0), ny = static_cast<int>(fy0);
  const double fx = ldx - fx0, fy = ldy - fy0;
  const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
  const int m = std::max(1, static_cast<int>(std::ceil(margin / scale)));
  const int x0 = std::max({m, 1, 1 - nx}), x1 = std::min({w - m, w - 1, w - 1 - nx});
  const int y0 = std::max({m, 1, 1 - ny}), y1 = std::min({h - m, h - 1, h - 1 - ny});
  if (x1 - x0 < 8 || y1 - y0 < 8) return std::numeric_limits<double>::infinity();
  const int xm = (x0 + x1) / 2, ym = (y0 + y1) / 2;
  double hxx[4] = {}, hxy[4] = {}, hyy[4] = {}, bx[4] = {}, by[4] = {};
  for (int y = y0; y < y1; ++y) {
    const float* cr = c + static_cast<std::size_t>(y) * w;
    const float* pr = p + static_cast<std::size_t>(y + ny) * w + nx;
    for (int x = x0; x < x1; ++x) {
      const int q = (y >= ym ? 2 : 0) + (x >= xm ? 1 : 0);
      const double pw = w00 * pr[x] + w10 * pr[x + 1] + w01 * pr[x + w] + w11 * pr[x + w + 1];
      const double res = static_cast<double>(cr[x]) - pw;
      const double gx = 0.5 * (static_cast<double>(cr[x + 1]) - cr[x - 1]);
      const double gy = 0.5 * (static_cast<double>(cr[x + w]) - cr[x - w]);
      hxx[q] += gx * gx;
      hxy[q] += gx * gy;
      hyy[q] += gy * gy;
      bx[q] += gx * res;
      by[q] += gy * res;
    }
  }
  // A quadrant without texture in both directions tells nothing; two must remain.
  double sx[4], sy[4], mx = 0, my = 0;
  bool ok[4];
  int used = 0;
  for (int q = 0; q < 4; ++q) {
    const double det = hxx[q] * hyy[q] - hxy[q] * hxy[q];
    ok[q] = det > 1e-12 * (hxx[q] + hyy[q]) * (hxx[q] + hyy[q]) && det > 0;
    if (!ok[q]) continue;
    sx[q] = (hyy[q] * bx[q] - hxy[q] * by[q]) / det;
    sy[q] = (hxx[q] * by[q] - hxy[q] * bx[q]) / det;
    mx += sx[q];
    my += sy[q];
    ++used;
  }
  if (used < 2) return std::numeric_limits<double>::infinity();
  mx /= used;
  my /= used;
  double spread = 0;
  for (int q = 0; q < 4; ++q)
    if (ok[q]) spread = std::max(spread, std::hypot(sx[q] - mx, sy[q] - my));
  return spread * scale;
}

}  // namespace irnuc::detail
