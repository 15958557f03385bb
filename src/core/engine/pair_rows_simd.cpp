// SPDX-License-Identifier: Apache-2.0
// Highway kernels of the structured method's per-row pair passes, for every x86 target, picked
// at run time.
#include "engine/pair_rows_simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/pair_rows_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void PairSlopesRowSimd(const float* HWY_RESTRICT u, const float* HWY_RESTRICT c,
                       const float* HWY_RESTRICT d, float hx, float hy, float* HWY_RESTRICT r,
                       float* HWY_RESTRICT qx, float* HWY_RESTRICT qy, int x0, int x1) {
  const hn::ScalableTag<float> df;
  const int N = static_cast<int>(hn::Lanes(df));
  const auto vhx = hn::Set(df, hx), vhy = hn::Set(df, hy), half = hn::Set(df, 0.5f);
  int x = x0;
  for (; x + N <= x1; x += N) {
    const auto sx = hn::Sub(hn::LoadU(df, c + x + 1), hn::LoadU(df, c + x - 1));
    const auto sy = hn::Sub(hn::LoadU(df, d + x), hn::LoadU(df, u + x));
    hn::StoreU(hn::Add(hn::Mul(vhx, sx), hn::Mul(vhy, sy)), df, r + x);
    hn::StoreU(hn::Mul(half, sx), df, qx + x);
    hn::StoreU(hn::Mul(half, sy), df, qy + x);
  }
  for (; x < x1; ++x) {
    const float sx = c[x + 1] - c[x - 1], sy = d[x] - u[x];
    r[x] = hx * sx + hy * sy;
    qx[x] = 0.5f * sx;
    qy[x] = 0.5f * sy;
  }
}

void PairResidualRowSimd(const float* HWY_RESTRICT yc, const float* HWY_RESTRICT yp,
                         const float* HWY_RESTRICT sp, const float* HWY_RESTRICT g1,
                         const float* HWY_RESTRICT g2, const float* HWY_RESTRICT c1,
                         const float* HWY_RESTRICT c2, float dr, const float* HWY_RESTRICT h1,
                         const float* HWY_RESTRICT h2, const float* HWY_RESTRICT qx,
                         const float* HWY_RESTRICT qy, const float* HWY_RESTRICT a1,
                         const float* HWY_RESTRICT a2, const float* HWY_RESTRICT u, float lvl,
                         float* HWY_RESTRICT e, float* HWY_RESTRICT q, int x0, int x1) {
  const hn::ScalableTag<float> df;
  const int N = static_cast<int>(hn::Lanes(df));
  const auto vdr = hn::Set(df, dr), vl = hn::Set(df, lvl);
  auto ld = [&](const float* v, int x) { return hn::LoadU(df, v + x); };
  int x = x0;
  for (; x + N <= x1; x += N) {
    auto t = hn::Sub(hn::Sub(ld(yc, x), ld(yp, x)), ld(sp, x));
    t = hn::Sub(t, hn::Sub(ld(g1, x), ld(g2, x)));
    t = hn::Sub(t, hn::Sub(ld(c1, x), ld(c2, x)));
    t = hn::Sub(hn::Sub(t, vdr), hn::Sub(ld(h1, x), ld(h2, x)));
    if (a1) t = hn::Sub(t, hn::Mul(hn::Sub(ld(a1, x), ld(a2, x)), hn::Sub(ld(u, x), vl)));
    hn::StoreU(t, df, e + x);
    const auto gx = ld(qx, x), gy = ld(qy, x);
    hn::StoreU(hn::Add(hn::Mul(gx, gx), hn::Mul(gy, gy)), df, q + x);
  }
  for (; x < x1; ++x) {
    float t = (yc[x] - yp[x] - sp[x]) - (g1[x] - g2[x]) - (c1[x] - c2[x]) - dr - (h1[x] - h2[x]);
    if (a1) t -= (a1[x] - a2[x]) * (u[x] - lvl);
    e[x] = t;
    q[x] = qx[x] * qx[x] + qy[x] * qy[x];
  }
}

// Eight partial sums as 8/N vectors of N ≤ 8 lanes: lane j of vector k is ps[k·N + j], so
// every target adds the same pixels in the same order.
void PairWeighRowSimd(float* HWY_RESTRICT e, float* HWY_RESTRICT q, float lim, float kq,
                      float* HWY_RESTRICT cs, float* HWY_RESTRICT cc, float* HWY_RESTRICT ps,
                      float* HWY_RESTRICT pc, int w) {
  const hn::CappedTag<float, 8> df;
  using V = hn::Vec<decltype(df)>;
  const int N = static_cast<int>(hn::Lanes(df)), K = 8 / N;
  const V vlim = hn::Set(df, lim), vkq = hn::Set(df, kq), one = hn::Set(df, 1.0f);
  const V nan = hn::Set(df, std::numeric_limits<float>::quiet_NaN());
  V s[8], k[8];
  for (int j = 0; j < K; ++j) {
    s[j] = hn::LoadU(df, ps + j * N);
    k[j] = hn::LoadU(df, pc + j * N);
  }
  int x = 0;
  for (; x + 8 <= w; x += 8)
    for (int j = 0; j < K; ++j) {
      const int i = x + j * N;
      const V v = hn::LoadU(df, e + i);
      const auto ok = hn::Le(hn::Abs(v), vlim);  // false for NaN
      const V wv = hn::Div(one, hn::Add(one, hn::Mul(vkq, hn::LoadU(df, q + i))));
      hn::StoreU(wv, df, q + i);
      const V vm = hn::IfThenElseZero(ok, hn::Mul(wv, v)), c = hn::IfThenElseZero(ok, wv);
      hn::StoreU(hn::Add(hn::LoadU(df, cs + i), vm), df, cs + i);
      hn::StoreU(hn::Add(hn::LoadU(df, cc + i), c), df, cc + i);
      s[j] = hn::Add(s[j], vm);
      k[j] = hn::Add(k[j], c);
      hn::StoreU(hn::IfThenElse(ok, v, nan), df, e + i);
    }
  for (int j = 0; j < K; ++j) {
    hn::StoreU(s[j], df, ps + j * N);
    hn::StoreU(k[j], df, pc + j * N);
  }
  for (; x < w; ++x) {
    const float v = e[x];
    const bool ok = std::fabs(v) <= lim;
    const float wv = 1.0f / (1.0f + kq * q[x]);
    q[x] = wv;
    const float vm = ok ? wv * v : 0.0f, c = ok ? wv : 0.0f;
    cs[x] += vm;
    cc[x] += c;
    ps[0] += vm;
    pc[0] += c;
    e[x] = ok ? v : std::numeric_limits<float>::quiet_NaN();
  }
}

void PairUpdateRowSimd(const float* HWY_RESTRICT e, const float* HWY_RESTRICT wt,
                       const float* HWY_RESTRICT cf, float r, float g, const float* HWY_RESTRICT u,
                       float lvl, float* HWY_RESTRICT o, int x0, int x1) {
  const hn::ScalableTag<float> df;
  const int N = static_cast<int>(hn::Lanes(df));
  const auto vr = hn::Set(df, r), vg = hn::Set(df, g), vl = hn::Set(df, lvl);
  int x = x0;
  for (; x + N <= x1; x += N) {
    const auto v = hn::LoadU(df, e + x);
    auto t =
        hn::Mul(hn::Mul(vg, hn::LoadU(df, wt + x)), hn::Sub(hn::Sub(v, vr), hn::LoadU(df, cf + x)));
    if (u) t = hn::Mul(t, hn::Sub(hn::LoadU(df, u + x), vl));
    hn::StoreU(hn::IfThenElseZero(hn::Eq(v, v), t), df, o + x);
  }
  for (; x < x1; ++x) {
    float t = g * wt[x] * (e[x] - r - cf[x]);
    if (u) t = t * (u[x] - lvl);
    o[x] = e[x] == e[x] ? t : 0.0f;
  }
}

// Four partial sums of each product as 4/N vectors of N ≤ 4 lanes (lane j of vector k is
// partial sum k·N + j), so every target adds the same pixels in the same order.
void ResidualShiftRowSumsSimd(const float* HWY_RESTRICT e, const float* HWY_RESTRICT qx,
                              const float* HWY_RESTRICT qy, float lim, int x0, int x1,
                              double* HWY_RESTRICT acc) {
  const hn::CappedTag<double, 4> dd;
  const hn::Rebind<float, decltype(dd)> df;
  using V = hn::Vec<decltype(dd)>;
  const int N = static_cast<int>(hn::Lanes(dd)), K = 4 / N;
  const V vlim = hn::Set(dd, static_cast<double>(lim));
  V t[5][4];
  for (int p = 0; p < 5; ++p)
    for (int k = 0; k < K; ++k) t[p][k] = hn::LoadU(dd, acc + 4 * p + k * N);
  int x = x0;
  for (; x + 4 <= x1; x += 4)
    for (int k = 0; k < K; ++k) {
      const int i = x + k * N;
      const V v0 = hn::PromoteTo(dd, hn::LoadU(df, e + i));
      const auto ok = hn::Le(hn::Abs(v0), vlim);  // false for NaN
      const V gx = hn::IfThenElseZero(ok, hn::PromoteTo(dd, hn::LoadU(df, qx + i)));
      const V gy = hn::IfThenElseZero(ok, hn::PromoteTo(dd, hn::LoadU(df, qy + i)));
      const V v = hn::IfThenElseZero(ok, v0);
      t[0][k] = hn::Add(t[0][k], hn::Mul(gx, gx));
      t[1][k] = hn::Add(t[1][k], hn::Mul(gy, gy));
      t[2][k] = hn::Add(t[2][k], hn::Mul(gx, gy));
      t[3][k] = hn::Add(t[3][k], hn::Mul(gx, v));
      t[4][k] = hn::Add(t[4][k], hn::Mul(gy, v));
    }
  for (int p = 0; p < 5; ++p)
    for (int k = 0; k < K; ++k) hn::StoreU(t[p][k], dd, acc + 4 * p + k * N);
  for (; x < x1; ++x) {
    const bool ok = std::fabs(e[x]) <= lim;
    const double gx = ok ? qx[x] : 0.0, gy = ok ? qy[x] : 0.0, v = ok ? e[x] : 0.0;
    const int j = (x - x0) & 3;
    acc[j] += gx * gx;
    acc[4 + j] += gy * gy;
    acc[8 + j] += gx * gy;
    acc[12 + j] += gx * v;
    acc[16 + j] += gy * v;
  }
}

void AppliedRowSimd(float r, const float* HWY_RESTRICT cx, float wg, const float* HWY_RESTRICT ga,
                    const float* HWY_RESTRICT gb, float ws, const float* HWY_RESTRICT sa,
                    const float* HWY_RESTRICT sb, float* HWY_RESTRICT a, int n) {
  const hn::ScalableTag<float> df;
  const int N = static_cast<int>(hn::Lanes(df));
  const auto vr = hn::Set(df, r), vg = hn::Set(df, wg), vs = hn::Set(df, ws);
  int x = 0;
  for (; x + N <= n; x += N) {
    const auto g = hn::Mul(vg, hn::Add(hn::LoadU(df, ga + x), hn::LoadU(df, gb + x)));
    const auto h = hn::Mul(vs, hn::Add(hn::LoadU(df, sa + x), hn::LoadU(df, sb + x)));
    hn::StoreU(hn::Add(hn::Add(hn::Add(vr, hn::LoadU(df, cx + x)), g), h), df, a + x);
  }
  for (; x < n; ++x) a[x] = r + cx[x] + wg * (ga[x] + gb[x]) + ws * (sa[x] + sb[x]);
}

void AppliedGainSimd(float wa, const float* HWY_RESTRICT aa, const float* HWY_RESTRICT ab, float lo,
                     float hi, float* HWY_RESTRICT g, std::size_t n) {
  const hn::ScalableTag<float> df;
  const std::size_t N = hn::Lanes(df);
  const auto vw = hn::Set(df, wa), vlo = hn::Set(df, lo), vhi = hn::Set(df, hi);
  const auto one = hn::Set(df, 1.0f);
  std::size_t i = 0;
  for (; i + N <= n; i += N) {
    const auto v = hn::Mul(vw, hn::Add(hn::LoadU(df, aa + i), hn::LoadU(df, ab + i)));
    hn::StoreU(hn::Add(one, hn::Min(hn::Max(v, vlo), vhi)), df, g + i);
  }
  for (; i < n; ++i) g[i] = 1.0f + std::min(std::max(wa * (aa[i] + ab[i]), lo), hi);
}

// Four partial sums as 4/M vectors of M ≤ 4 lanes (lane j of vector k is partial sum k·M + j).
double SumFloats(const float* HWY_RESTRICT v, std::size_t n) {
  const hn::CappedTag<double, 4> dd;
  const hn::Rebind<float, decltype(dd)> df;
  using V = hn::Vec<decltype(dd)>;
  const std::size_t M = hn::Lanes(dd), K = 4 / M;
  V s[4];
  for (std::size_t k = 0; k < K; ++k) s[k] = hn::Zero(dd);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (std::size_t k = 0; k < K; ++k)
      s[k] = hn::Add(s[k], hn::PromoteTo(dd, hn::LoadU(df, v + i + k * M)));
  double p[4];
  for (std::size_t k = 0; k < K; ++k) hn::StoreU(s[k], dd, p + k * M);
  for (; i < n; ++i) p[0] += v[i];
  return (p[0] + p[1]) + (p[2] + p[3]);
}

double PlaneUpdateRowSimd(float* HWY_RESTRICT g, const float* HWY_RESTRICT a,
                          const float* HWY_RESTRICT bs, int lo, int hi, bool sub_first, int w) {
  const hn::ScalableTag<float> df;
  const int N = static_cast<int>(hn::Lanes(df));
  auto apply = [&](int x0, int x1, const float* b) {
    int x = x0;
    for (; x + N <= x1; x += N) {
      const auto gv = hn::LoadU(df, g + x), av = hn::LoadU(df, a + x);
      const auto bv = b ? hn::LoadU(df, b + x) : hn::Zero(df);
      hn::StoreU(sub_first ? hn::Add(hn::Sub(gv, bv), av) : hn::Sub(hn::Add(gv, av), bv), df,
                 g + x);
    }
    for (; x < x1; ++x) {
      const float bx = b ? b[x] : 0.0f;
      g[x] = sub_first ? (g[x] - bx) + a[x] : (g[x] + a[x]) - bx;
    }
  };
  const int l = std::min(lo, w), h = std::max(hi, l);
  apply(0, l, nullptr);
  apply(l, std::min(h, w), bs);
  apply(std::min(h, w), w, nullptr);
  return SumFloats(g, static_cast<std::size_t>(w));
}

}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace irnuc::detail {

HWY_EXPORT(PairSlopesRowSimd);
HWY_EXPORT(PairResidualRowSimd);
HWY_EXPORT(PairWeighRowSimd);
HWY_EXPORT(PairUpdateRowSimd);
HWY_EXPORT(ResidualShiftRowSumsSimd);
HWY_EXPORT(AppliedRowSimd);
HWY_EXPORT(AppliedGainSimd);
HWY_EXPORT(SumFloats);
HWY_EXPORT(PlaneUpdateRowSimd);

void pair_slopes_row(const float* u, const float* c, const float* d, float hx, float hy, float* r,
                     float* qx, float* qy, int x0, int x1) noexcept {
  HWY_DYNAMIC_DISPATCH(PairSlopesRowSimd)(u, c, d, hx, hy, r, qx, qy, x0, x1);
}

void pair_residual_row(const float* yc, const float* yp, const float* sp, const float* g1,
                       const float* g2, const float* c1, const float* c2, float dr, const float* h1,
                       const float* h2, const float* qx, const float* qy, const float* a1,
                       const float* a2, const float* u, float lvl, float* e, float* q, int x0,
                       int x1) noexcept {
  HWY_DYNAMIC_DISPATCH(PairResidualRowSimd)
  (yc, yp, sp, g1, g2, c1, c2, dr, h1, h2, qx, qy, a1, a2, u, lvl, e, q, x0, x1);
}

void pair_weigh_row(float* e, float* q, float lim, float kq, float* cs, float* cc, float* ps,
                    float* pc, int w) noexcept {
  HWY_DYNAMIC_DISPATCH(PairWeighRowSimd)(e, q, lim, kq, cs, cc, ps, pc, w);
}

void pair_update_row(const float* e, const float* wt, const float* cf, float r, float g,
                     const float* u, float lvl, float* o, int x0, int x1) noexcept {
  HWY_DYNAMIC_DISPATCH(PairUpdateRowSimd)(e, wt, cf, r, g, u, lvl, o, x0, x1);
}

void residual_shift_row_sums(const float* e, const float* qx, const float* qy, float lim, int x0,
                             int x1, double* acc) noexcept {
  HWY_DYNAMIC_DISPATCH(ResidualShiftRowSumsSimd)(e, qx, qy, lim, x0, x1, acc);
}

void applied_row(float r, const float* cx, float wg, const float* ga, const float* gb, float ws,
                 const float* sa, const float* sb, float* a, int n) noexcept {
  HWY_DYNAMIC_DISPATCH(AppliedRowSimd)(r, cx, wg, ga, gb, ws, sa, sb, a, n);
}

void applied_gain(float wa, const float* aa, const float* ab, float lo, float hi, float* g,
                  std::size_t n) noexcept {
  HWY_DYNAMIC_DISPATCH(AppliedGainSimd)(wa, aa, ab, lo, hi, g, n);
}

double sum_floats(const float* v, std::size_t n) noexcept {
  return HWY_DYNAMIC_DISPATCH(SumFloats)(v, n);
}

double plane_update_row(float* g, const float* a, const float* bs, int lo, int hi, bool sub_first,
                        int w) noexcept {
  return HWY_DYNAMIC_DISPATCH(PlaneUpdateRowSimd)(g, a, bs, lo, hi, sub_first, w);
}

}  // namespace irnuc::detail
#endif  // HWY_ONCE
