// SPDX-License-Identifier: Apache-2.0
// Banded least squares of line offsets from pair differences (see line_solve.hpp).
#include "engine/line_solve.hpp"

#include <algorithm>
#include <cmath>

namespace irnuc::detail {

// A solution beyond the state's level bound (2^36 DN) comes from no real pattern: a crafted
// system's, refused like one that is not positive definite.
constexpr double kMaxOffset = 68719476736.0;

void LineSystem::resize(int lines, int max_band) {
  n = lines;
  band = std::max(0, std::min(max_band, lines - 1));
  a.assign(static_cast<std::size_t>(n) * (band + 1), 0.0);
  b.assign(static_cast<std::size_t>(n), 0.0);
}

void LineSystem::clear() {
  std::fill(a.begin(), a.end(), 0.0);
  std::fill(b.begin(), b.end(), 0.0);
}

void LineSystem::decay(double keep) noexcept {
  for (double& v : a) v *= keep;
  for (double& v : b) v *= keep;
}

void LineSystem::add(int x, int d, double t, double w) noexcept {
  // (c_i − c_j − t)² with i the lower line: the gradient's rows i and j, and their coupling.
  int i = x, j = x + d;
  double s = t;
  if (j < i) {
    std::swap(i, j);
    s = -t;
  }
  const std::size_t stride = static_cast<std::size_t>(band) + 1;
  a[static_cast<std::size_t>(i) * stride] += w;
  a[static_cast<std::size_t>(j) * stride] += w;
  a[static_cast<std::size_t>(j) * stride + static_cast<std::size_t>(j - i)] -= w;
  b[static_cast<std::size_t>(i)] += w * s;
  b[static_cast<std::size_t>(j)] -= w * s;
}

bool LineSystem::solve(float* c, double ridge, std::vector<double>& work) const noexcept {
  if (n <= 0) return false;
  const std::size_t stride = static_cast<std::size_t>(band) + 1;
  double diag = 0;
  for (int i = 0; i < n; ++i) diag += a[static_cast<std::size_t>(i) * stride];
  diag /= n;
  if (!(diag > 0) || !std::isfinite(diag)) return false;
  // Band Cholesky L·Lᵀ in place of a copy: row i of L holds (i, i − k) for k = 0..band.
  work.resize(static_cast<std::size_t>(n) * (stride + 1));
  std::copy(a.begin(), a.end(), work.begin());
  double* z = work.data() + static_cast<std::size_t>(n) * stride;
  const double eps = ridge * diag;
  for (int i = 0; i < n; ++i) work[static_cast<std::size_t>(i) * stride] += eps;
  for (int i = 0; i < n; ++i) {
    double* li = work.data() + static_cast<std::size_t>(i) * stride;
    const int k0 = std::min(band, i);
    for (int k = k0; k >= 1; --k) {  // L(i, j) for j = i − k, left to right
      const int j = i - k;
      const double* lj = work.data() + static_cast<std::size_t>(j) * stride;
      double s = li[k];
      // Σ over m < j in both bands: L(i, m)·L(j, m), m = i − p = j − q.
      const int q0 = std::min(band, j), pmax = std::min(band, i);
      for (int q = 1; q <= q0 && k + q <= pmax; ++q) s -= li[k + q] * lj[q];
      li[k] = s / lj[0];
    }
    double s = li[0];
    for (int k = 1; k <= k0; ++k) s -= li[k] * li[k];
    if (!(s > 0) || !std::isfinite(s)) return false;
    li[0] = std::sqrt(s);
  }
  // L·y = b, then Lᵀ·c = y, in double until the end.
  for (int i = 0; i < n; ++i) {
    const double* li = work.data() + static_cast<std::size_t>(i) * stride;
    double s = b[static_cast<std::size_t>(i)];
    for (int k = 1; k <= std::min(band, i); ++k) s -= li[k] * z[static_cast<std::size_t>(i - k)];
    z[static_cast<std::size_t>(i)] = s / li[0];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = z[static_cast<std::size_t>(i)];
    for (int k = 1; k <= band && i + k < n; ++k)
      s -= work[static_cast<std::size_t>(i + k) * stride + static_cast<std::size_t>(k)] *
           z[static_cast<std::size_t>(i + k)];
    z[static_cast<std::size_t>(i)] = s / work[static_cast<std::size_t>(i) * stride];
  }
  double mean = 0;
  for (int i = 0; i < n; ++i) mean += z[static_cast<std::size_t>(i)];
  mean /= n;
  for (int i = 0; i < n; ++i) {
    if (!(std::fabs(z[static_cast<std::size_t>(i)]) <= kMaxOffset)) return false;
  }
  for (int i = 0; i < n; ++i) c[i] = static_cast<float>(z[static_cast<std::size_t>(i)] - mean);
  return true;
}

}  // namespace irnuc::detail
