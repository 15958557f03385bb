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
// the scalar loop's order, so the result does not depend on the target. Four vectors at a time:
// their chains of additions are independent.
void GaussianRowInteriorSimd(const float* HWY_RESTRICT row, float* HWY_RESTRICT t, int ia, int ib,
                             const float* HWY_RESTRICT taps, int r, float all) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto inv_all = hn::Set(d, all);
  int x = ia;
  for (; x + 4 * N <= ib; x += 4 * N) {
    auto s0 = hn::Zero(d), s1 = hn::Zero(d), s2 = hn::Zero(d), s3 = hn::Zero(d);
    for (int k = 0; k <= 2 * r; ++k) {
      const auto g = hn::Set(d, taps[k]);
      const float* q = row + x + k - r;
      s0 = hn::Add(s0, hn::Mul(g, hn::LoadU(d, q)));
      s1 = hn::Add(s1, hn::Mul(g, hn::LoadU(d, q + N)));
      s2 = hn::Add(s2, hn::Mul(g, hn::LoadU(d, q + 2 * N)));
      s3 = hn::Add(s3, hn::Mul(g, hn::LoadU(d, q + 3 * N)));
    }
    hn::StoreU(hn::Div(s0, inv_all), d, t + x);
    hn::StoreU(hn::Div(s1, inv_all), d, t + x + N);
    hn::StoreU(hn::Div(s2, inv_all), d, t + x + 2 * N);
    hn::StoreU(hn::Div(s3, inv_all), d, t + x + 3 * N);
  }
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

// Rows lo..hi of tmp weighted into one output row, each lane summing the rows in order from 0
// (add_scaled's order) in a register; four vectors at a time.
void GaussianColumnSimd(const float* HWY_RESTRICT tmp, float* HWY_RESTRICT o, int w, int lo, int hi,
                        const float* HWY_RESTRICT taps, float inv) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  int x = 0;
  for (; x + 4 * N <= w; x += 4 * N) {
    auto s0 = hn::Zero(d), s1 = hn::Zero(d), s2 = hn::Zero(d), s3 = hn::Zero(d);
    for (int yy = lo; yy <= hi; ++yy) {
      const auto g = hn::Set(d, taps[yy - lo] * inv);
      const float* q = tmp + static_cast<std::ptrdiff_t>(yy) * w + x;
      s0 = hn::Add(s0, hn::Mul(g, hn::LoadU(d, q)));
      s1 = hn::Add(s1, hn::Mul(g, hn::LoadU(d, q + N)));
      s2 = hn::Add(s2, hn::Mul(g, hn::LoadU(d, q + 2 * N)));
      s3 = hn::Add(s3, hn::Mul(g, hn::LoadU(d, q + 3 * N)));
    }
    hn::StoreU(s0, d, o + x);
    hn::StoreU(s1, d, o + x + N);
    hn::StoreU(s2, d, o + x + 2 * N);
    hn::StoreU(s3, d, o + x + 3 * N);
  }
  for (; x + N <= w; x += N) {
    auto s = hn::Zero(d);
    for (int yy = lo; yy <= hi; ++yy)
      s = hn::Add(s, hn::Mul(hn::Set(d, taps[yy - lo] * inv),
                             hn::LoadU(d, tmp + static_cast<std::ptrdiff_t>(yy) * w + x)));
    hn::StoreU(s, d, o + x);
  }
  for (; x < w; ++x) {
    float s = 0;
    for (int yy = lo; yy <= hi; ++yy)
      s += taps[yy - lo] * inv * tmp[static_cast<std::ptrdiff_t>(yy) * w + x];
    o[x] = s;
  }
}

void SubtractQuotientsSimd(float* o, const float* in, const double* HWY_RESTRICT s,
                           const double* HWY_RESTRICT cols, double rows, int n) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const auto vr = hn::Set(dd, rows);
  int x = 0;
  for (; x + N <= n; x += N) {
    const auto q = hn::Div(hn::LoadU(dd, s + x), hn::Mul(vr, hn::LoadU(dd, cols + x)));
    hn::StoreU(hn::Sub(hn::LoadU(df, in + x), hn::DemoteTo(df, q)), df, o + x);
  }
  for (; x < n; ++x) o[x] = in[x] - static_cast<float>(s[x] / (rows * cols[x]));
}

void ColumnSumStepSimd(const double* p, const float* HWY_RESTRICT a, const float* HWY_RESTRICT s,
                       double* o, int n) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const int N = static_cast<int>(hn::Lanes(dd));
  int x = 0;
  if (a && s) {
    for (; x + N <= n; x += N)
      hn::StoreU(hn::Sub(hn::Add(hn::LoadU(dd, p + x), hn::PromoteTo(dd, hn::LoadU(df, a + x))),
                         hn::PromoteTo(dd, hn::LoadU(df, s + x))),
                 dd, o + x);
    for (; x < n; ++x) o[x] = (p[x] + static_cast<double>(a[x])) - static_cast<double>(s[x]);
  } else if (a) {
    for (; x + N <= n; x += N)
      hn::StoreU(hn::Add(hn::LoadU(dd, p + x), hn::PromoteTo(dd, hn::LoadU(df, a + x))), dd, o + x);
    for (; x < n; ++x) o[x] = p[x] + static_cast<double>(a[x]);
  } else if (s) {
    for (; x + N <= n; x += N)
      hn::StoreU(hn::Sub(hn::LoadU(dd, p + x), hn::PromoteTo(dd, hn::LoadU(df, s + x))), dd, o + x);
    for (; x < n; ++x) o[x] = p[x] - static_cast<double>(s[x]);
  } else if (o != p) {
    for (; x < n; ++x) o[x] = p[x];
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace irnuc::detail {

HWY_EXPORT(GaussianRowInteriorSimd);
HWY_EXPORT(GaussianColumnSimd);
HWY_EXPORT(SubtractQuotientsSimd);
HWY_EXPORT(ColumnSumStepSimd);

void gaussian_row_interior(const float* row, float* t, int ia, int ib, const float* taps, int r,
                           float all) noexcept {
  HWY_DYNAMIC_DISPATCH(GaussianRowInteriorSimd)(row, t, ia, ib, taps, r, all);
}

void gaussian_column(const float* tmp, float* o, int w, int lo, int hi, const float* taps,
                     float inv) noexcept {
  HWY_DYNAMIC_DISPATCH(GaussianColumnSimd)(tmp, o, w, lo, hi, taps, inv);
}

void subtract_quotients(float* o, const float* in, const double* s, const double* cols, double rows,
                        int n) noexcept {
  HWY_DYNAMIC_DISPATCH(SubtractQuotientsSimd)(o, in, s, cols, rows, n);
}

void column_sum_step(const double* p, const float* a, const float* s, double* o, int n) noexcept {
  HWY_DYNAMIC_DISPATCH(ColumnSumStepSimd)(p, a, s, o, n);
}

}  // namespace irnuc::detail
#endif  // HWY_ONCE
