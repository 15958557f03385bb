// SPDX-License-Identifier: Apache-2.0
// Least squares of a coarse bilinear offset surface from pair differences (see shading_solve.hpp).
#include "engine/shading_solve.hpp"

#include <algorithm>
#include <cmath>

namespace irnuc::detail {

// A solution beyond the state's level bound (2^36 DN) comes from no real pattern: a crafted
// system's, refused like one that is not positive definite.
constexpr double kMaxOffset = 68719476736.0;

void ShadingSystem::resize(int width, int height, int cell_px) {
  w = width;
  h = height;
  cell = std::max(2, cell_px);
  gx = (std::max(w, 2) - 2) / cell + 2;
  gy = (std::max(h, 2) - 2) / cell + 2;
  k = gx * gy;
  a.assign(static_cast<std::size_t>(k) * k, 0.0);
  b.assign(static_cast<std::size_t>(k), 0.0);
}

void ShadingSystem::clear() {
  std::fill(a.begin(), a.end(), 0.0);
  std::fill(b.begin(), b.end(), 0.0);
}

void ShadingSystem::decay(double keep) noexcept {
  for (double& v : a) v *= keep;
  for (double& v : b) v *= keep;
}

int ShadingSystem::basis(double x, double y, int* idx, double* wt) const noexcept {
  x = std::clamp(x, 0.0, static_cast<double>(w - 1)) / cell;
  y = std::clamp(y, 0.0, static_cast<double>(h - 1)) / cell;
  const int ix = std::min(static_cast<int>(x), gx - 2), iy = std::min(static_cast<int>(y), gy - 2);
  const double fx = x - ix, fy = y - iy;
  idx[0] = iy * gx + ix;
  idx[1] = idx[0] + 1;
  idx[2] = idx[0] + gx;
  idx[3] = idx[2] + 1;
  wt[0] = (1 - fx) * (1 - fy);
  wt[1] = fx * (1 - fy);
  wt[2] = (1 - fx) * fy;
  wt[3] = fx * fy;
  return 4;
}

void ShadingSystem::add(double px, double py, double dx, double dy, double t, double wgt) noexcept {
  int idx[8];
  double g[8];
  basis(px, py, idx, g);
  basis(px + dx, py + dy, idx + 4, g + 4);
  for (int i = 4; i < 8; ++i) g[i] = -g[i];
  const std::size_t kk = static_cast<std::size_t>(k);
  for (int i = 0; i < 8; ++i) {
    const double gi = wgt * g[i];
    b[static_cast<std::size_t>(idx[i])] += gi * t;
    double* row = a.data() + static_cast<std::size_t>(idx[i]) * kk;
    for (int j = 0; j < 8; ++j) row[idx[j]] += gi * g[j];
  }
}

double ShadingSystem::value(const float* theta, double x, double y) const noexcept {
  int idx[4];
  double g[4];
  basis(x, y, idx, g);
  double s = 0;
  for (int i = 0; i < 4; ++i) s += g[i] * theta[idx[i]];
  return s;
}

bool ShadingSystem::solve(float* theta, double ridge, std::vector<double>& work) const noexcept {
  if (k <= 0) return false;
  const std::size_t kk = static_cast<std::size_t>(k);
  double diag = 0;
  for (std::size_t i = 0; i < kk; ++i) diag += a[i * kk + i];
  diag /= k;
  if (!(diag > 0) || !std::isfinite(diag)) return false;
  work.resize(kk * kk + kk);
  double* l = work.data();
  double* z = l + kk * kk;
  const double eps = ridge * diag;
  // Cholesky of the lower triangle, row by row.
  for (std::size_t i = 0; i < kk; ++i) {
    const double* ai = a.data() + i * kk;
    double* li = l + i * kk;
    for (std::size_t j = 0; j <= i; ++j) {
      const double* lj = l + j * kk;
      double s = ai[j] + (i == j ? eps : 0.0);
      for (std::size_t m = 0; m < j; ++m) s -= li[m] * lj[m];
      if (i == j) {
        if (!(s > 0) || !std::isfinite(s)) return false;
        li[i] = std::sqrt(s);
      } else {
        li[j] = s / lj[j];
      }
    }
  }
  for (std::size_t i = 0; i < kk; ++i) {
    double s = b[i];
    const double* li = l + i * kk;
    for (std::size_t m = 0; m < i; ++m) s -= li[m] * z[m];
    z[i] = s / li[i];
  }
  for (std::size_t i = kk; i-- > 0;) {
    double s = z[i];
    for (std::size_t r = i + 1; r < kk; ++r) s -= l[r * kk + i] * z[r];
    z[i] = s / l[i * kk + i];
  }
  double mean = 0;
  for (std::size_t i = 0; i < kk; ++i) {
    if (!(std::fabs(z[i]) <= kMaxOffset)) return false;
    mean += z[i];
  }
  mean /= k;
  for (std::size_t i = 0; i < kk; ++i) theta[i] = static_cast<float>(z[i] - mean);
  return true;
}

void ShadingSystem::render(const float* theta, float* plane, int y0, int y1) const noexcept {
  for (int y = y0; y < y1; ++y) {
    const double fy = static_cast<double>(y) / cell;
    const int iy = std::min(static_cast<int>(fy), gy - 2);
    const float ty = static_cast<float>(fy - iy);
    const float* t0 = theta + static_cast<std::size_t>(iy) * gx;
    const float* t1 = t0 + gx;
    float* o = plane + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const double fx = static_cast<double>(x) / cell;
      const int ix = std::min(static_cast<int>(fx), gx - 2);
      const float tx = static_cast<float>(fx - ix);
      const float top = t0[ix] + tx * (t0[ix + 1] - t0[ix]);
      const float bot = t1[ix] + tx * (t1[ix + 1] - t1[ix]);
      o[x] = top + ty * (bot - top);
    }
  }
}

}  // namespace irnuc::detail
