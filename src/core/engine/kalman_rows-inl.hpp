// SPDX-License-Identifier: Apache-2.0
// Internal: the one row loop around the per-pixel Kalman step (kalman_update-inl.hpp), with the
// stages as template options: the plain update of `kalman` (T from the kernel's prefix sums or
// from a row of T) and the staged update of kalman-dg / kalman-robust (gate, edge-aware R,
// limited innovation, guard, bounded output). Included per Highway target by the SIMD kernels
// and for the static target by the scalar reference, which runs it on one-lane descriptors:
// the scalar kernels are this code at one lane.
#if defined(IRNUC_KALMAN_ROWS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef IRNUC_KALMAN_ROWS_INL_H_
#undef IRNUC_KALMAN_ROWS_INL_H_
#else
#define IRNUC_KALMAN_ROWS_INL_H_
#endif

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include <hwy/highway.h>

#include "engine/kalman_kernel.hpp"
#include "engine/kalman_update-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace rowloop {
namespace hn = hwy::HWY_NAMESPACE;

/// Samples of type In as float lanes.
template <class DF, class In>
HWY_INLINE hn::Vec<DF> LoadPixels(DF df, const In* HWY_RESTRICT p) {
  if constexpr (std::is_same_v<In, float>) {
    return hn::LoadU(df, p);
  } else {
    const hn::RebindToSigned<DF> di;
    return hn::ConvertTo(df, hn::PromoteTo(di, hn::LoadU(hn::Rebind<In, DF>(), p)));
  }
}

/// The float planes of one row a stage reads and writes (null: not used by this stage).
enum Plane : int { kA, kB, kPaa, kPab, kPbb, kOut, kT, kYref, kTref, kR, kIx, kPlanes };
/// Passed by value, so that once inlined its pointers live in registers: stores through float
/// pointers may alias memory, and would force a reload of every pointer per vector.
struct RowPlanes {
  float* p[kPlanes];
  float* operator[](int i) const { return p[i]; }
  float*& operator[](int i) { return p[i]; }
};
// Padding lanes of the row tail hold a benign state (A = 1, P = I, R = 1) so they stay finite;
// they are masked out of the sums and never copied back.
inline constexpr float kPad[kPlanes] = {1, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0};
inline constexpr bool kRead[kPlanes] = {true, true, true, true, true, false,
                                        true, true, true, true, true};
inline constexpr bool kWritten[kPlanes] = {true,  true, true, true,  true, true,
                                           false, true, true, false, false};

/// Calls f(std::integral_constant<int, i>) for every plane i: constant indices, so that a
/// RowPlanes can live in registers (a runtime index would keep it in memory).
template <class F, int... I>
HWY_INLINE void ForEachPlane(F&& f, std::integer_sequence<int, I...>) {
  (f(std::integral_constant<int, I>{}), ...);
}
template <class F>
HWY_INLINE void ForEachPlane(F&& f) {
  ForEachPlane(f, std::make_integer_sequence<int, kPlanes>{});
}

/// The one row loop: stage.Vec<kMasked>(df, x, y, valid, p, o, lanes) runs the pixels x ..
/// x + N − 1, whose plane i starts at p[i] + o. Y is the input, or with `obs` the finite
/// observations there (valid = finite). Full vectors work in place, on plane pointers advanced
/// by N per vector (one register each, no per-plane address arithmetic); the tail goes through
/// lane buffers so the same vector code (and rounding) handles it without touching memory past
/// the row.
template <class DF, class In, class Stage>
HWY_INLINE void RowLoop(DF df, const In* HWY_RESTRICT yrow, const float* HWY_RESTRICT obs, int w,
                        const RowPlanes planes, Stage& stage) {
  const int n = static_cast<int>(hn::Lanes(df));
  const auto all = hn::FirstN(df, static_cast<std::size_t>(n));
  const auto observe = [&](const In* y, const float* o, hn::Vec<DF>& yv, hn::Mask<DF>& valid) {
    yv = LoadPixels(df, y);
    valid = all;
    if (o) {
      const auto yo = hn::LoadU(df, o);
      valid = hn::IsFinite(yo);
      yv = hn::IfThenElse(valid, yo, yv);
    }
  };
  int x = 0;
  RowPlanes cur = planes;
  for (; x + n <= w; x += n) {
    hn::Vec<DF> yv;
    hn::Mask<DF> valid;
    observe(yrow + x, obs ? obs + x : nullptr, yv, valid);
    stage.template Vec<false>(df, x, yv, valid, cur, 0, all);
    ForEachPlane([&](auto plane) {
      constexpr int i = decltype(plane)::value;
      if (cur[i]) cur[i] += n;
    });
  }
  if (x < w) {
    constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(float);
    const std::size_t len = static_cast<std::size_t>(w - x);
    HWY_ALIGN In yb[kMax] = {};
    HWY_ALIGN float ob[kMax] = {};
    HWY_ALIGN float buf[kPlanes][kMax];
    RowPlanes tail;
    ForEachPlane([&](auto plane) {
      constexpr int i = decltype(plane)::value;
      tail[i] = planes[i] ? buf[i] : nullptr;
      if (!planes[i]) return;
      std::fill(buf[i], buf[i] + kMax, kPad[i]);
      if (kRead[i]) std::copy_n(planes[i] + x, len, buf[i]);
    });
    std::copy_n(yrow + x, len, yb);
    if (obs) std::copy_n(obs + x, len, ob);
    hn::Vec<DF> yv;
    hn::Mask<DF> valid;
    observe(yb, obs ? ob : nullptr, yv, valid);
    stage.template Vec<true>(df, x, yv, valid, tail, 0, hn::FirstN(df, len));
    ForEachPlane([&](auto plane) {
      constexpr int i = decltype(plane)::value;
      if (planes[i] && kWritten[i]) std::copy_n(buf[i], len, planes[i] + x);
    });
  }
}

/// The filter state of the pixels whose planes start at p[i] + o.
template <class DF>
HWY_INLINE kernel::StepState<hn::Vec<DF> > LoadState(DF df, const RowPlanes p, int o) {
  return {hn::LoadU(df, p[kA] + o), hn::LoadU(df, p[kB] + o), hn::LoadU(df, p[kPaa] + o),
          hn::LoadU(df, p[kPab] + o), hn::LoadU(df, p[kPbb] + o)};
}
template <class DF>
HWY_INLINE void StoreState(DF df, const kernel::StepState<hn::Vec<DF> >& st, const RowPlanes p,
                           int o) {
  hn::StoreU(st.a, df, p[kA] + o);
  hn::StoreU(st.b, df, p[kB] + o);
  hn::StoreU(st.paa, df, p[kPaa] + o);
  hn::StoreU(st.pab, df, p[kPab] + o);
  hn::StoreU(st.pbb, df, p[kPbb] + o);
}

/// Lane sums of P_AA, P_BB, K_A and K_B over a row (padding lanes masked out).
template <class DF>
struct StepSums {
  hn::Vec<DF> p_a, p_b, k_a, k_b;
  explicit StepSums(DF df) : p_a(hn::Zero(df)), p_b(p_a), k_a(p_a), k_b(p_a) {}
  template <bool kMasked>
  HWY_INLINE void Add(hn::Mask<DF> lanes, const kernel::StepState<hn::Vec<DF> >& st, hn::Vec<DF> ka,
                      hn::Vec<DF> kb) {
    if constexpr (kMasked) {
      p_a = hn::Add(p_a, hn::IfThenElseZero(lanes, st.paa));
      p_b = hn::Add(p_b, hn::IfThenElseZero(lanes, st.pbb));
      k_a = hn::Add(k_a, hn::IfThenElseZero(lanes, ka));
      k_b = hn::Add(k_b, hn::IfThenElseZero(lanes, kb));
    } else {
      (void)lanes;
      p_a = hn::Add(p_a, st.paa);
      p_b = hn::Add(p_b, st.pbb);
      k_a = hn::Add(k_a, ka);
      k_b = hn::Add(k_b, kb);
    }
  }
  template <class RowSums>
  HWY_INLINE void Finish(DF df, RowSums& rs) const {
    rs.p_a = hn::GetLane(hn::SumOfLanes(df, p_a));
    rs.p_b = hn::GetLane(hn::SumOfLanes(df, p_b));
    rs.k_a = hn::GetLane(hn::SumOfLanes(df, k_a));
    rs.k_b = hn::GetLane(hn::SumOfLanes(df, k_b));
  }
};

/// T of the plain stage from the row's kT plane (the scalar reference's precomputed row).
struct TFromPlane {
  template <class DF>
  HWY_INLINE hn::Vec<DF> operator()(DF df, int /*x*/, const RowPlanes p, int o) const {
    return hn::LoadU(df, p[kT] + o);
  }
};

/// The plain stage (`kalman`): eqs 5–7, output (Y − B̂)/max(Â, kMinGain) and the row sums.
/// TFn gives T of the pixels at x (TFromPlane, or the SIMD kernel's prefix-sum mean).
template <class DF, class TFn>
struct PlainStage {
  kernel::StepConsts<hn::Vec<DF> > step;
  hn::Vec<DF> rr;
  StepSums<DF> sums;
  TFn t_at;

  PlainStage(DF df, const KalmanConsts& c, TFn t)
      : step(kernel::MakeStepConsts<hn::Vec<DF> >([df](float v) { return hn::Set(df, v); }, c.alpha,
                                                  c.beta, c.q_a, c.q_b, false)),
        rr(hn::Set(df, c.r)),
        sums(df),
        t_at(t) {}

  HWY_INLINE void StartRow(DF df) { sums = StepSums<DF>(df); }

  template <bool kMasked>
  HWY_INLINE void Vec(DF df, int x, hn::Vec<DF> yv, hn::Mask<DF> /*valid*/, const RowPlanes p,
                      int o, hn::Mask<DF> lanes) {
    const auto t = t_at(df, x, p, o);
    auto st = LoadState(df, p, o);
    hn::Vec<DF> ka, kb;
    kernel::KalmanStep<false, false>(yv, t, rr, rr, step, st, ka, kb);
    StoreState(df, st, p, o);
    hn::StoreU(kernel::CorrectedOut(yv, st, step), df, p[kOut] + o);
    sums.template Add<kMasked>(lanes, st, ka, kb);
  }

  HWY_INLINE void Finish(DF df, KalmanRowSums& rs) const { sums.Finish(df, rs); }
};

/// The plain `kalman` row y: planes of the state at `base`, T from t_at.
template <class DF, class In, class TFn>
HWY_INLINE void PlainRow(DF df, const In* HWY_RESTRICT yrow, float* orow, const KalmanPlanes& s,
                         std::size_t base, int w, float* t_row, const PlainStage<DF, TFn>& stage,
                         KalmanRowSums& rs) {
  const RowPlanes planes = {{s.a + base, s.b + base, s.paa + base, s.pab + base, s.pbb + base, orow,
                             t_row, nullptr, nullptr, nullptr, nullptr}};
  // A local copy: its constants and sums stay in registers across the row (stores through the
  // planes' float pointers may alias vectors in memory).
  PlainStage<DF, TFn> st = stage;
  st.StartRow(df);
  RowLoop(df, yrow, static_cast<const float*>(nullptr), w, planes, st);
  st.Finish(df, rs);
}

/// The staged stage (kalman-dg, kalman-robust): the gate on T (or Y) with its structure term,
/// flat windows, R per pixel (kR plane, or the base R), kernel::StagedStep, the bounded output
/// and the row sums. kMayPredict = false: gated pixels are frozen (the prediction is skipped).
template <class DF, bool kMayPredict>
struct StagedStage {
  kernel::StepConsts<hn::Vec<DF> > step;
  hn::Vec<DF> rr, g, climit, lo, hi, gs;  // gs = gate_structure/√edge
  hn::Vec<DF> flat_r, giy;
  hn::Mask<DF> predict, gate_off, flat_on;
  bool on_mean;
  StepSums<DF> sums;
  hn::Vec<DF> o_sum, y_lo, y_hi;
  std::size_t updated = 0;

  StagedStage(DF df, const StagedConsts& c)
      : step(kernel::MakeStepConsts<hn::Vec<DF> >([df](float v) { return hn::Set(df, v); }, c.alpha,
                                                  c.beta, c.q_a, c.q_b, c.revert)),
        rr(hn::Set(df, c.r)),
        g(hn::Set(df, c.gate)),
        climit(hn::Set(df, c.clamp > 0 ? c.clamp : HUGE_VALF)),
        lo(hn::Set(df, c.out_lo)),
        hi(hn::Set(df, c.out_hi)),
        gs(hn::Set(df, c.edge > 0 ? c.gate_structure / std::sqrt(c.edge) : 0.0f)),
        flat_r(hn::Set(df, c.flat_r)),
        giy(hn::Zero(df)),
        predict(hn::FirstN(df, c.predict ? hn::Lanes(df) : 0)),
        gate_off(hn::FirstN(df, c.gate > 0 ? 0 : hn::Lanes(df))),
        flat_on(hn::FirstN(df, c.flat_open && c.edge > 0 ? hn::Lanes(df) : 0)),
        on_mean(c.gate_on_mean),
        sums(df),
        o_sum(hn::Zero(df)),
        y_lo(o_sum),
        y_hi(o_sum) {}

  /// giy = 1/√(window height) of the row.
  HWY_INLINE void StartRow(DF df, float giy_row) {
    giy = hn::Set(df, giy_row);
    sums = StepSums<DF>(df);
    o_sum = hn::Zero(df);
    y_lo = hn::Set(df, HUGE_VALF);
    y_hi = hn::Set(df, -HUGE_VALF);
    updated = 0;
  }

  template <bool kMasked>
  HWY_INLINE void Vec(DF df, int /*x*/, hn::Vec<DF> yv, hn::Mask<DF> valid, const RowPlanes p,
                      int o, hn::Mask<DF> lanes) {
    const auto t = hn::LoadU(df, p[kT] + o);
    const auto r = p[kR] ? hn::LoadU(df, p[kR] + o) : rr;
    const auto yr = hn::LoadU(df, p[kYref] + o), tr = hn::LoadU(df, p[kTref] + o);
    const auto watched = on_mean ? t : yv;
    const auto ref = on_mean ? tr : yr;
    // (g·ix)·giy in this order, as kalman-dg always computed it.
    auto thr = on_mean ? hn::Mul(hn::Mul(g, hn::LoadU(df, p[kIx] + o)), giy) : g;
    thr = hn::Add(thr, hn::Mul(gs, hn::Sqrt(hn::Max(hn::Sub(r, rr), step.zero))));
    auto open = hn::Or(hn::Gt(hn::Abs(hn::Sub(watched, ref)), thr), gate_off);
    open = hn::And(open, valid);
    const auto moved = open;
    open = hn::Or(open, hn::And(hn::And(flat_on, hn::Le(r, flat_r)), valid));
    auto st = LoadState(df, p, o);
    hn::Vec<DF> ka, kb;
    kernel::StagedStep<kMayPredict>(yv, t, r, climit, open, predict, step, st, ka, kb);
    StoreState(df, st, p, o);
    hn::StoreU(hn::IfThenElse(open, yv, yr), df, p[kYref] + o);
    hn::StoreU(hn::IfThenElse(open, t, tr), df, p[kTref] + o);
    const auto out = hn::Min(hn::Max(kernel::CorrectedOut(yv, st, step), lo), hi);
    hn::StoreU(out, df, p[kOut] + o);
    if constexpr (kMasked) {
      updated += hn::CountTrue(df, hn::And(moved, lanes));
      o_sum = hn::Add(o_sum, hn::IfThenElseZero(lanes, out));
      y_lo = hn::Min(y_lo, hn::IfThenElse(lanes, yv, y_lo));
      y_hi = hn::Max(y_hi, hn::IfThenElse(lanes, yv, y_hi));
    } else {
      updated += hn::CountTrue(df, moved);
      o_sum = hn::Add(o_sum, out);
      y_lo = hn::Min(y_lo, yv);
      y_hi = hn::Max(y_hi, yv);
    }
    sums.template Add<kMasked>(lanes, st, ka, kb);
  }

  HWY_INLINE void Finish(DF df, StagedRowSums& rs) const {
    sums.Finish(df, rs);
    rs.updated = static_cast<long>(updated);
    rs.out_sum = hn::GetLane(hn::SumOfLanes(df, o_sum));
    rs.y_lo = hn::GetLane(hn::MinOfLanes(df, y_lo));
    rs.y_hi = hn::GetLane(hn::MaxOfLanes(df, y_hi));
  }
};

/// The staged row loop of a band: both stage variants built once, the row run by the one that
/// matches c.predict (without prediction, kalman-robust's closed lanes are not computed at all).
template <class DF>
struct StagedRows {
  StagedStage<DF, true> with_predict;
  StagedStage<DF, false> frozen;
  bool predict;
  StagedRows(DF df, const StagedConsts& c)
      : with_predict(df, c), frozen(df, c), predict(c.predict) {}

  /// Row y: `t_row` (and `r_row`, null = base R) of the row, `ix` 1/√(window width) per column.
  template <class In>
  HWY_INLINE void Row(DF df, const In* HWY_RESTRICT yrow, const float* HWY_RESTRICT obs,
                      float* orow, const StagedPlanes& s, std::size_t base, int w, float* t_row,
                      float* r_row, const float* ix, float giy, StagedRowSums& rs) {
    // ix is only read (kWritten[kIx] is false).
    const RowPlanes planes = {{s.k.a + base, s.k.b + base, s.k.paa + base, s.k.pab + base,
                               s.k.pbb + base, orow, t_row, s.yref + base, s.tref + base, r_row,
                               const_cast<float*>(ix)}};
    const auto run = [&](auto stage) {  // a local copy, as in PlainRow
      stage.StartRow(df, giy);
      RowLoop(df, yrow, obs, w, planes, stage);
      stage.Finish(df, rs);
    };
    if (predict)
      run(with_predict);
    else
      run(frozen);
  }
};

}  // namespace rowloop
}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#endif  // include guard
