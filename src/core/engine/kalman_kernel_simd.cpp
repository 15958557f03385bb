// SPDX-License-Identifier: Apache-2.0
// Highway SIMD kernel of the `kalman` method, compiled for every x86 target and picked at run
// time: running column sums, prefix-sum local mean, eqs 5–7 and the output in one row pass.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/window_sums.hpp"
#include "framework/pixel_dispatch.hpp"
#include "irnuc/simd.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/kalman_kernel_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "engine/kalman_rows-inl.hpp"
#include "engine/kalman_update-inl.hpp"
#include "engine/window_sums-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using namespace wsum;  // NOLINT: the window-sum engine of this target

#if HWY_TARGET == HWY_SCALAR
// Single-lane vectors have no halves to widen into: this target is the scalar reference itself.
void KalmanBandSimd(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                    const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                    KalmanRowSums* row_sums) {
  kalman_band_scalar(in, out, s, c, y0, y1, ws, row_sums);
}
void LocalMeanSimd(AnyConstView in, FrameView<float> out, int radius, int y0, int y1,
                   KalmanWorkspace& ws) {
  kalman_local_mean_scalar(in, out, radius, y0, y1, ws);
}
void StagedBandSimd(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                    const StagedPlanes& s, const StagedConsts& c, int y0, int y1,
                    KalmanWorkspace& ws, StagedRowSums* row_sums) {
  staged_band_scalar(in, obs, out, s, c, y0, y1, ws, row_sums);
}
void WindowSumsSimd(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                    double* sq) {
  window_sums_scalar(in, r, y0, y1, ws, sum, sq);
}
#else

// Local mean of N pixels at x: window sum = one prefix difference, divided by the clipped
// pixel count c. It must be the float the scalar code gets from static_cast<float>(double(s)/c),
// which (a quotient of integers s < 2³¹, c < 2¹⁴, value < 2¹⁶ lies ≥ 2⁻³⁹ relative away from any
// float midpoint, unless it is one, and then a double holds it exactly) is the correctly rounded
// float quotient RN(s/c). Three ways to get it, cheapest first:
//  * s < 2²⁴ (exact in float), interior column (c = rows·(2r+1) with rows ≤ 127, so c has at
//    most 2⁶ as a factor and s/c is never a float midpoint): q0 = s·(1/c), one exact FMA
//    residual s − c·q0 and q1 = q0 + residual·(1/c), which is within 2⁻²⁴ ulp of s/c, far closer
//    than the ≥ 2⁻¹⁵ ulp to the nearest rounding boundary, so q1 = RN(s/c);
//  * s < 2²⁴ elsewhere: a float division, correctly rounded by IEEE;
//  * otherwise the same in double (quotient to double, then to float, exactly as the scalar code;
//    the interior again with the FMA residual, which gives the exact quotient when a double
//    holds it and is within a double ulp, so also rounds to RN(s/c), otherwise).
struct RowMeanCtx {
  int r, w;
  double rows, rcp_interior, cnt_interior;
  float rows_f, rcp_interior_f, cnt_interior_f;
  const double* cols;
  const float* cols_f;
};

template <class DF>
HWY_INLINE hn::Vec<DF> MeanInt(DF df, const std::uint32_t* HWY_RESTRICT prefix, int x,
                               const RowMeanCtx& m) {
  const hn::RebindToUnsigned<DF> du;
  const hn::RebindToSigned<DF> di;
  const hn::Repartition<double, DF> dd;
  const hn::Half<hn::RebindToSigned<DF> > dih;
  const hn::Half<DF> dfh;
  const std::size_t half = hn::Lanes(dd);
  const auto s =
      hn::BitCast(di, hn::Sub(hn::LoadU(du, prefix + x + 2 * m.r + 1), hn::LoadU(du, prefix + x)));
  const bool interior = x >= m.r && x + static_cast<int>(hn::Lanes(df)) + m.r <= m.w;
  if (hn::AllTrue(di, hn::Lt(s, hn::Set(di, 1 << 24)))) {
    const auto sf = hn::ConvertTo(df, s);
#if HWY_NATIVE_FMA
    if (interior) {
      const auto rcp = hn::Set(df, m.rcp_interior_f), cnt = hn::Set(df, m.cnt_interior_f);
      const auto q0 = hn::Mul(sf, rcp);
      return hn::MulAdd(hn::NegMulAdd(cnt, q0, sf), rcp, q0);
    }
#endif
    return hn::Div(sf, hn::Mul(hn::Set(df, m.rows_f), hn::LoadU(df, m.cols_f + x)));
  }
  const auto s_lo = hn::PromoteTo(dd, hn::LowerHalf(dih, s));
  const auto s_hi = hn::PromoteTo(dd, hn::UpperHalf(dih, s));
  hn::Vec<hn::Repartition<double, DF> > q_lo, q_hi;
#if HWY_NATIVE_FMA
  if (interior) {
    const auto rcp = hn::Set(dd, m.rcp_interior), cnt = hn::Set(dd, m.cnt_interior);
    const auto q0_lo = hn::Mul(s_lo, rcp), q0_hi = hn::Mul(s_hi, rcp);
    q_lo = hn::MulAdd(hn::NegMulAdd(cnt, q0_lo, s_lo), rcp, q0_lo);
    q_hi = hn::MulAdd(hn::NegMulAdd(cnt, q0_hi, s_hi), rcp, q0_hi);
  } else
#endif
  {
    const auto rows = hn::Set(dd, m.rows);
    q_lo = hn::Div(s_lo, hn::Mul(rows, hn::LoadU(dd, m.cols + x)));
    q_hi = hn::Div(s_hi, hn::Mul(rows, hn::LoadU(dd, m.cols + x + half)));
  }
  return hn::Combine(df, hn::DemoteTo(dfh, q_hi), hn::DemoteTo(dfh, q_lo));
}

template <class DF>
HWY_INLINE hn::Vec<DF> MeanDouble(DF df, const double* HWY_RESTRICT prefix, int x,
                                  const RowMeanCtx& m) {
  const hn::Repartition<double, DF> dd;
  const hn::Half<DF> dfh;
  const std::size_t half = hn::Lanes(dd);
  const auto rows = hn::Set(dd, m.rows);
  const double* hi = prefix + x + 2 * m.r + 1;
  const double* lo = prefix + x;
  const auto q_lo = hn::Div(hn::Sub(hn::LoadU(dd, hi), hn::LoadU(dd, lo)),
                            hn::Mul(rows, hn::LoadU(dd, m.cols + x)));
  const auto q_hi = hn::Div(hn::Sub(hn::LoadU(dd, hi + half), hn::LoadU(dd, lo + half)),
                            hn::Mul(rows, hn::LoadU(dd, m.cols + x + half)));
  return hn::Combine(df, hn::DemoteTo(dfh, q_hi), hn::DemoteTo(dfh, q_lo));
}

template <class DF, class TP>
HWY_INLINE hn::Vec<DF> RowMean(DF df, const TP* prefix, int x, const RowMeanCtx& m) {
  if constexpr (std::is_same_v<TP, double>)
    return MeanDouble(df, prefix, x, m);
  else
    return MeanInt(df, prefix, x, m);
}

// Only T of a row, for the local-mean benchmark and tests.
template <class DF, class TP>
HWY_INLINE void MeanRow(DF df, float* HWY_RESTRICT orow, const TP* prefix, const RowMeanCtx& m) {
  const int n = static_cast<int>(hn::Lanes(df)), w = m.w;
  int x = 0;
  for (; x + n <= w; x += n) hn::StoreU(RowMean(df, prefix, x, m), df, orow + x);
  if (x < w) {
    HWY_ALIGN float ob[HWY_MAX_BYTES / sizeof(float)];
    hn::Store(RowMean(df, prefix, x, m), df, ob);
    std::copy_n(ob, w - x, orow + x);
  }
}

template <bool kMeanOnly, class In>
void BandT(ConstView<In> in, FrameView<float> out, const KalmanPlanes* s, const KalmanConsts& c,
           int y0, int y1, KalmanWorkspace& ws, KalmanRowSums* row_sums) noexcept {
  if (y0 >= y1) return;
  using DF = hn::ScalableTag<float>;
  const DF df;
  const int w = in.width, h = in.height, r = c.radius;
  WindowColumns<AccTag<DF, In> > cols(ws, r);
  const auto* prefix = cols.prefix;
  const ClippedRows clipped{r, h};
  RowMeanCtx m{r, w, 0.0, 0.0, 0.0, 0.0f, 0.0f, 0.0f, ws.cols(), ws.cols_f()};
  const double cols_interior = 2.0 * r + 1;
  const auto t_at = [&m, prefix](DF d, int x, const rowloop::RowPlanes, int) {
    return RowMean(d, prefix, x, m);
  };
  rowloop::PlainStage<DF, decltype(t_at)> stage(df, c, t_at);
  for (int y = y0; y < y1; ++y) {
    cols.Advance(in, clipped, y, y0);
    const int rows = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
    m.rows = rows;
    m.cnt_interior = rows * cols_interior;
    m.rcp_interior = 1.0 / m.cnt_interior;
    m.rows_f = static_cast<float>(rows);
    m.cnt_interior_f = static_cast<float>(m.cnt_interior);
    m.rcp_interior_f = 1.0f / m.cnt_interior_f;
    if constexpr (kMeanOnly) {
      MeanRow(df, out.row(y), prefix, m);
    } else {
      rowloop::PlainRow(df, in.row(y), out.row(y), *s, static_cast<std::size_t>(y) * w, w, nullptr,
                        stage, row_sums[y]);
    }
  }
}

template <bool kMeanOnly>
void Dispatch(AnyConstView in, FrameView<float> out, const KalmanPlanes* s, const KalmanConsts& c,
              int y0, int y1, KalmanWorkspace& ws, KalmanRowSums* rs) noexcept {
  with_input(in, [&](auto v) { BandT<kMeanOnly>(v, out, s, c, y0, y1, ws, rs); });
}

void KalmanBandSimd(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                    const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                    KalmanRowSums* row_sums) {
  Dispatch<false>(in, out, &s, c, y0, y1, ws, row_sums);
}

void LocalMeanSimd(AnyConstView in, FrameView<float> out, int radius, int y0, int y1,
                   KalmanWorkspace& ws) {
  KalmanConsts c{};
  c.radius = radius;
  Dispatch<true>(in, out, nullptr, c, y0, y1, ws, nullptr);
}
// ---- The staged kernel (kalman-dg, kalman-robust) ----

// T = float(sum / count) of every column of row y, and with `edge` R_eff from the window
// variance, var = (count·Σy² − (Σy)²)/count² (exact numerator for integer samples, so no
// division but one multiplication by 1/count²). Interior columns (the full 2r+1 window) read the
// prefix contiguously; for integer samples their T is the correctly rounded float quotient
// without a double division (as MeanInt of the kalman kernel: s < 2²⁴, count = rows·(2r+1)).
template <class TP>
HWY_INLINE void MeanAndNoiseRow(const TP* HWY_RESTRICT prefix, const double* HWY_RESTRICT pre2,
                                const WindowBounds& win, int y, int w, bool edge, bool mean,
                                const StagedConsts& c, float* HWY_RESTRICT t_row,
                                float* HWY_RESTRICT r_row) {
  const int r = win.radius;
  const double rows = win.yhi[y] - win.ylo[y] + 1;
  const int xi0 = std::min(r, w), xi1 = std::max(xi0, w - r);  // interior [xi0, xi1)
  auto one = [&](int x, int lo, int hi, double cnt) {
    const double sum = WindowSum(prefix, lo, hi, r);
    if (mean) t_row[x] = static_cast<float>(sum / cnt);
    if (edge) {
      const double num = cnt * (pre2[hi + 1 + r] - pre2[lo + r]) - sum * sum;
      const double excess = num * (1.0 / (cnt * cnt)) - static_cast<double>(c.s2);
      r_row[x] = excess > 0 ? static_cast<float>(c.r + c.edge * excess) : c.r;
    }
  };
  for (int x = 0; x < xi0; ++x) one(x, win.xlo[x], win.xhi[x], win.cols[x] * rows);
  const double cnt_i = (2.0 * r + 1) * rows;
  // Interior: the same double arithmetic in vectors (two halves of double lanes per float vector).
  using DF = hn::ScalableTag<float>;
  const DF df;
  const hn::Repartition<double, DF> dd;
  const hn::Half<DF> dfh;
  const int n = static_cast<int>(hn::Lanes(df)), half = static_cast<int>(hn::Lanes(dd));
  const auto cnt = hn::Set(dd, cnt_i), s2 = hn::Set(dd, static_cast<double>(c.s2));
  const auto inv_cnt2 = hn::Set(dd, 1.0 / (cnt_i * cnt_i));
  const auto rr_d = hn::Set(dd, static_cast<double>(c.r)),
             edge_d = hn::Set(dd, static_cast<double>(c.edge));
  const auto rr_f = hn::Set(df, c.r);
  const auto cnt_f = hn::Set(df, static_cast<float>(cnt_i)),
             rcp_f = hn::Set(df, 1.0f / static_cast<float>(cnt_i));
  int x = xi0;
  for (; x + n <= xi1; x += n) {
    hn::Vec<decltype(dd)> s_lo, s_hi;
    bool t_done = false;
    if constexpr (std::is_same_v<TP, double>) {
      s_lo = hn::Sub(hn::LoadU(dd, prefix + x + 2 * r + 1), hn::LoadU(dd, prefix + x));
      s_hi =
          hn::Sub(hn::LoadU(dd, prefix + x + half + 2 * r + 1), hn::LoadU(dd, prefix + x + half));
    } else {
      const hn::RebindToUnsigned<DF> du;
      const hn::RebindToSigned<DF> di;
      const hn::Half<hn::RebindToSigned<DF> > dih;
      const auto si = hn::BitCast(
          di, hn::Sub(hn::LoadU(du, prefix + x + 2 * r + 1), hn::LoadU(du, prefix + x)));
      if (mean && hn::AllTrue(di, hn::Lt(si, hn::Set(di, 1 << 24)))) {
        const auto sf = hn::ConvertTo(df, si);
#if HWY_NATIVE_FMA
        const auto q0 = hn::Mul(sf, rcp_f);
        hn::StoreU(hn::MulAdd(hn::NegMulAdd(cnt_f, q0, sf), rcp_f, q0), df, t_row + x);
#else
        hn::StoreU(hn::Div(sf, cnt_f), df, t_row + x);
#endif
        t_done = true;
      }
      if (!edge && (t_done || !mean)) continue;
      s_lo = hn::PromoteTo(dd, hn::LowerHalf(dih, si));
      s_hi = hn::PromoteTo(dd, hn::UpperHalf(dih, si));
    }
    if (mean && !t_done) {
      const auto q_lo = hn::Div(s_lo, cnt), q_hi = hn::Div(s_hi, cnt);
      hn::StoreU(hn::Combine(df, hn::DemoteTo(dfh, q_hi), hn::DemoteTo(dfh, q_lo)), df, t_row + x);
    }
    if (edge) {
      auto noise = [&](hn::Vec<decltype(dd)> sv, int xo) {
        const auto sq = hn::Sub(hn::LoadU(dd, pre2 + xo + 2 * r + 1), hn::LoadU(dd, pre2 + xo));
        const auto num = hn::Sub(hn::Mul(cnt, sq), hn::Mul(sv, sv));
        return hn::Sub(hn::Mul(num, inv_cnt2), s2);
      };
      const auto ex_lo = noise(s_lo, x), ex_hi = noise(s_hi, x + half);
      const auto rd = hn::Combine(df, hn::DemoteTo(dfh, hn::Add(rr_d, hn::Mul(edge_d, ex_hi))),
                                  hn::DemoteTo(dfh, hn::Add(rr_d, hn::Mul(edge_d, ex_lo))));
      const auto pos = hn::Combine(df, hn::DemoteTo(dfh, ex_hi), hn::DemoteTo(dfh, ex_lo));
      hn::StoreU(hn::IfThenElse(hn::Gt(pos, hn::Zero(df)), rd, rr_f), df, r_row + x);
    }
  }
  for (; x < xi1; ++x) one(x, x - r, x + r, cnt_i);
  for (int x = xi1; x < w; ++x) one(x, win.xlo[x], win.xhi[x], win.cols[x] * rows);
}

template <class In>
void StagedBandT(ConstView<In> in, ConstView<float> obs, FrameView<float> out,
                 const StagedPlanes& s, const StagedConsts& c, int y0, int y1, KalmanWorkspace& ws,
                 StagedRowSums* row_sums) noexcept {
  if (y0 >= y1) return;
  using DF = hn::ScalableTag<float>;
  const DF df;
  const WindowBounds& win = *c.win;
  const int w = in.width, r = win.radius;
  const TableRows rows_of{win.ylo.data(), win.yhi.data()};
  WindowColumns<AccTag<DF, In> > cols(ws, r);
  SquareColumns<hn::Repartition<double, DF> > squares(ws, r);
  const bool edge = c.edge > 0, ext = s.t_ext != nullptr, sums = !ext || edge;
  rowloop::StagedRows<DF> stage(df, c);
  for (int y = y0; y < y1; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    if (sums) {
      cols.Advance(in, rows_of, y, y0);
      if (edge) squares.Advance(in, rows_of, y, y0);
      MeanAndNoiseRow(cols.prefix, squares.prefix, win, y, w, edge, !ext, c, ws.t_row(),
                      ws.r_row());
    }
    if (ext) std::copy_n(s.t_ext + base, w, ws.t_row());
    stage.Row(df, in.row(y), obs.data ? obs.row(y) : nullptr, out.row(y), s, base, w, ws.t_row(),
              edge ? ws.r_row() : nullptr, win.inv_sqrt_w.data(), win.inv_sqrt_h[y], row_sums[y]);
    if (c.column_sums) {
      double* HWY_RESTRICT co = ws.col_out();
      const float* HWY_RESTRICT o = out.row(y);
      if (y == y0) std::fill(co, co + w, 0.0);
      for (int x = 0; x < w; ++x) co[x] += static_cast<double>(o[x]);
    }
  }
}

void StagedBandSimd(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                    const StagedPlanes& s, const StagedConsts& c, int y0, int y1,
                    KalmanWorkspace& ws, StagedRowSums* row_sums) {
  with_input(in, [&](auto v) { StagedBandT(v, obs, out, s, c, y0, y1, ws, row_sums); });
}
void WindowSumsSimd(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                    double* sq) {
  using DF = hn::ScalableTag<float>;
  with_input(in, [&](auto v) {
    using In = std::remove_const_t<std::remove_pointer_t<decltype(v.data)> >;
    ClippedSums<AccTag<DF, In>, hn::Repartition<double, DF> >(v, r, y0, y1, ws, sum, sq);
  });
}
#endif  // HWY_TARGET == HWY_SCALAR

const char* TargetNameSimd() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace irnuc::detail {

HWY_EXPORT(KalmanBandSimd);
HWY_EXPORT(LocalMeanSimd);
HWY_EXPORT(StagedBandSimd);
HWY_EXPORT(TargetNameSimd);
HWY_EXPORT(WindowSumsSimd);

void kalman_band(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                 const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                 KalmanRowSums* row_sums) noexcept {
  HWY_DYNAMIC_DISPATCH(KalmanBandSimd)(in, out, s, c, y0, y1, ws, row_sums);
}

void kalman_local_mean(AnyConstView in, FrameView<float> out, int radius, int y0, int y1,
                       KalmanWorkspace& ws) noexcept {
  HWY_DYNAMIC_DISPATCH(LocalMeanSimd)(in, out, radius, y0, y1, ws);
}

void staged_band(AnyConstView in, ConstView<float> obs, FrameView<float> out, const StagedPlanes& s,
                 const StagedConsts& c, int y0, int y1, KalmanWorkspace& ws,
                 StagedRowSums* row_sums) noexcept {
  HWY_DYNAMIC_DISPATCH(StagedBandSimd)(in, obs, out, s, c, y0, y1, ws, row_sums);
}

void window_sums(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                 double* sq) noexcept {
  HWY_DYNAMIC_DISPATCH(WindowSumsSimd)(in, r, y0, y1, ws, sum, sq);
}

std::string kalman_simd_target() { return HWY_DYNAMIC_DISPATCH(TargetNameSimd)(); }

}  // namespace irnuc::detail

namespace irnuc {
std::string simd_target() { return detail::kalman_simd_target(); }
}  // namespace irnuc

namespace irnuc::detail {

std::vector<std::string> kalman_simd_targets() {
  std::vector<std::string> names;
  // SupportedAndGeneratedTargets lists lowest bit first, which on x86 is the best target.
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets())
    names.emplace_back(hwy::TargetName(t));
  return names;
}

bool kalman_force_simd_target(const std::string& name) {
  hwy::SetSupportedTargetsForTest(0);  // the list below must not be the previous restriction
  if (name.empty()) return true;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    if (name == hwy::TargetName(t)) {
      hwy::SetSupportedTargetsForTest(t);
      return true;
    }
  }
  return false;
}

}  // namespace irnuc::detail
#endif  // HWY_ONCE
