// SPDX-License-Identifier: Apache-2.0
// Highway kernels of the separable Gaussian's inner loops, for every x86 target, picked at run
// time.
#include "engine/gaussian_simd.hpp"

#include <cstddef>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/gaussian_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Lanes of x side by side, the taps outermost within each vector: every lane sums its taps in
// the scalar loop's order, so the result does not depend on the target.
void GaussianRowInteriorSimd(const float* HWY_RESTRICT row, float* HWY_RESTRICT t, int ia, int ib,
                             const float* HWY_RESTRICT taps, int r, float all) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto inv_all = hn::Set(d, all);
  int x = ia;
  for (; x + N <= ib; x += N) {
    auto s = hn::Zero(d);
    for (int k = 0; k <= 2 * r; ++k)
      s = hn::Add(s, hn::Mul(hn::Set(d, taps[k]), hn::LoadU(d, row + x + k - r)));
    hn::StoreU(hn::Div(s, inv_all), d, t + x);
  }
  for (; x < ib; ++x) {
    float s = 0;
    for (int k = 0; k <= 2 * r; ++k) s += taps[k] * row[x + k - r];
    t[x] = s / all;
  }
}

void AddScaledSimd(float* HWY_RESTRICT o, const float* HWY_RESTRICT t, float g, int n) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto vg = hn::Set(d, g);
  int x = 0;
  for (; x + N <= n; x += N)
    hn::StoreU(hn::Add(hn::LoadU(d, o + x), hn::Mul(vg, hn::LoadU(d, t + x))), d, o + x);
  for (; x < n; ++x) o[x] += g * t[x];
}

void SubtractQuotientsSimd(float* HWY_RESTRICT o, const double* HWY_RESTRICT s,
                           const double* HWY_RESTRICT cols, double rows, int n) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const auto vr = hn::Set(dd, rows);
  int x = 0;
  for (; x + N <= n; x += N) {
    const auto q = hn::Div(hn::LoadU(dd, s + x), hn::Mul(vr, hn::LoadU(dd, cols + x)));
    hn::StoreU(hn::Sub(hn::LoadU(df, o + x), hn::DemoteTo(df, q)), df, o + x);
  }
  for (; x < n; ++x) o[x] -= static_cast<float>(s[x] / (rows * cols[x]));
}

}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace irnuc::detail {

HWY_EXPORT(GaussianRowInteriorSimd);
HWY_EXPORT(AddScaledSimd);
HWY_EXPORT(SubtractQuotientsSimd);

void gaussian_row_interior(const float* row, float* t, int ia, int ib, const float* taps, int r,
                           float all) noexcept {
  HWY_DYNAMIC_DISPATCH(GaussianRowInteriorSimd)(row, t, ia, ib, taps, r, all);
}

void add_scaled(float* o, const float* t, float g, int n) noexcept {
  HWY_DYNAMIC_DISPATCH(AddScaledSimd)(o, t, g, n);
}

void subtract_quotients(float* o, const double* s, const double* cols, double rows,
                        int n) noexcept {
  HWY_DYNAMIC_DISPATCH(SubtractQuotientsSimd)(o, s, cols, rows, n);
}

}  // namespace irnuc::detail
#endif  // HWY_ONCE
