// SPDX-License-Identifier: Apache-2.0
// Smooth random profiles and planes for the simulator's shading and bands (see sim_lowfreq.hpp).
#include "sim/sim_lowfreq.hpp"

#include <cmath>
#include <cstddef>

namespace irnuc::detail {
namespace {

// Uniform cubic B-spline basis at fraction t in [0, 1), knots i-1 .. i+2.
void bspline(double t, double w[4]) {
  const double s = 1 - t, t2 = t * t, t3 = t2 * t;
  w[0] = s * s * s / 6;
  w[1] = (3 * t3 - 6 * t2 + 4) / 6;
  w[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
  w[3] = t3 / 6;
}

// Knot index and basis weights of every sample position: knot j sits at (j − 1 − phase)·cell.
struct Knots {
  std::vector<int> base;
  std::vector<double> w;  // 4 per sample
  int count = 0;
};

Knots knots(int n, double cell, double phase) {
  Knots k;
  k.base.resize(static_cast<std::size_t>(n));
  k.w.resize(4 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / cell + phase;
    const int j = static_cast<int>(std::floor(u));
    k.base[static_cast<std::size_t>(i)] = j;
    bspline(u - j, &k.w[4 * static_cast<std::size_t>(i)]);
  }
  k.count = k.base.empty() ? 0 : k.base.back() + 4;
  return k;
}

void normalise(std::vector<double>& v, double sigma) {
  if (v.empty()) return;
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0;
  for (double& x : v) {
    x -= mean;
    ss += x * x;
  }
  const double sd = std::sqrt(ss / static_cast<double>(v.size()));
  const double f = sd > 0 ? sigma / sd : 0.0;
  for (double& x : v) x *= f;
}

}  // namespace

std::vector<double> smooth_profile(int n, double cell, double sigma, Rng& rng) {
  const Knots k = knots(n, cell, rng.uniform());
  std::vector<double> c(static_cast<std::size_t>(k.count));
  for (double& v : c) v = rng.normal();
  std::vector<double> out(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const std::size_t b = static_cast<std::size_t>(k.base[static_cast<std::size_t>(i)]);
    const double* w = &k.w[4 * static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(i)] =
        w[0] * c[b] + w[1] * c[b + 1] + w[2] * c[b + 2] + w[3] * c[b + 3];
  }
  normalise(out, sigma);
  return out;
}

std::vector<double> smooth_plane(int w, int h, double cell, double sigma, Rng& rng) {
  const Knots kx = knots(w, cell, rng.uniform());
  const Knots ky = knots(h, cell, rng.uniform());
  const std::size_t cw = static_cast<std::size_t>(kx.count);
  std::vector<double> c(cw * static_cast<std::size_t>(ky.count));
  for (double& v : c) v = rng.normal();
  // Separable: interpolate every knot row along x, then along y.
  std::vector<double> rows(static_cast<std::size_t>(ky.count) * static_cast<std::size_t>(w));
  for (int r = 0; r < ky.count; ++r)
    for (int x = 0; x < w; ++x) {
      const std::size_t b = static_cast<std::size_t>(r) * cw +
                            static_cast<std::size_t>(kx.base[static_cast<std::size_t>(x)]);
      const double* wt = &kx.w[4 * static_cast<std::size_t>(x)];
      rows[static_cast<std::size_t>(r) * w + x] =
          wt[0] * c[b] + wt[1] * c[b + 1] + wt[2] * c[b + 2] + wt[3] * c[b + 3];
    }
  std::vector<double> out(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) {
    const std::size_t b = static_cast<std::size_t>(ky.base[static_cast<std::size_t>(y)]);
    const double* wt = &ky.w[4 * static_cast<std::size_t>(y)];
    for (int x = 0; x < w; ++x)
      out[static_cast<std::size_t>(y) * w + x] =
          wt[0] * rows[b * w + x] + wt[1] * rows[(b + 1) * w + x] + wt[2] * rows[(b + 2) * w + x] +
          wt[3] * rows[(b + 3) * w + x];
  }
  normalise(out, sigma);
  return out;
}

}  // namespace irnuc::detail
