// SPDX-License-Identifier: Apache-2.0
// Internal: the one per-pixel Kalman update (eqs 5–7 in the stable covariance form) shared by the
// scalar reference and every Highway SIMD target. Included once per target inside the
// HWY_NAMESPACE of the including file (Highway's "-inl" convention). V is float or a Highway
// float vector; the operations are the free functions below for float and Highway's own
// (found by argument-dependent lookup) for vectors, so scalar and SIMD evaluate the same
// expression with the same rounding (the build uses no FP contraction).
#if defined(IRNUC_KALMAN_UPDATE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef IRNUC_KALMAN_UPDATE_INL_H_
#undef IRNUC_KALMAN_UPDATE_INL_H_
#else
#define IRNUC_KALMAN_UPDATE_INL_H_
#endif

#include <algorithm>
#include <cmath>

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace kernel {

// Scalar lanes: the operations the vector code gets from Highway.
inline float Add(float a, float b) { return a + b; }
inline float Sub(float a, float b) { return a - b; }
inline float Mul(float a, float b) { return a * b; }
inline float Div(float a, float b) { return a / b; }
inline float Max(float a, float b) { return std::max(a, b); }
inline float Min(float a, float b) { return std::min(a, b); }
inline float Abs(float a) { return std::fabs(a); }
inline float Neg(float a) { return -a; }
inline float Sqrt(float a) { return std::sqrt(a); }
inline bool IsFinite(float a) { return std::isfinite(a); }
inline bool Gt(float a, float b) { return a > b; }
inline bool Lt(float a, float b) { return a < b; }
inline bool And(bool a, bool b) { return a && b; }
inline bool Or(bool a, bool b) { return a || b; }
inline float IfThenElse(bool m, float a, float b) { return m ? a : b; }
inline float IfThenElseZero(bool m, float a) { return m ? a : 0.0f; }

// kMinGain of kalman_kernel.hpp, repeated so this file needs no other include.
inline constexpr float kMinGainInl = 1e-3f;

/// Constants of the update, as lanes of V.
template <class V>
struct StepConsts {
  V alpha, beta, a2, b2, ab, qa, qb, one, zero, min_gain;
  V a_off;  ///< 1 − α when the gain reverts to 1, else 0 (used by the staged update)
};

/// Builds StepConsts from the scalar constants with `set` (float → V).
template <class V, class Set>
HWY_INLINE StepConsts<V> MakeStepConsts(Set set, float alpha, float beta, float qa, float qb,
                                        bool revert) {
  return {set(alpha),
          set(beta),
          set(alpha * alpha),
          set(beta * beta),
          set(alpha * beta),
          set(qa),
          set(qb),
          set(1.0f),
          set(0.0f),
          set(kMinGainInl),
          set(revert ? 1.0f - alpha : 0.0f)};
}

/// The filter state of N pixels (in: prior, out: posterior).
template <class V>
struct StepState {
  V a, b, paa, pab, pbb;
};

/// One predictor step of eqs 5–7 for observation y, irradiance t and observation noise r:
///   u = P_AA t + P_AB, v = P_AB t + P_BB, F = max(t u + v + R, R), e = y − (A t + B),
///   K_A = α u / F, K_B = β v / F, A ← α A [+ (1 − α)] + K_A e, B ← β B + K_B e,
///   det = max(P_AA P_BB − P_AB², 0),
///   P_AA ← α² (det + R P_AA)/F + Q_AA, P_AB ← αβ (R P_AB − t det)/F,
///   P_BB ← β² (t² det + R P_BB)/F + Q_BB.
/// kRevert adds k.a_off to the gain prediction (Gauss–Markov mean 1 instead of 0). kClamp
/// limits the innovation to ±c DN (robust, Huber-like update: an outlier moves the state by at
/// most K·c; c = +inf is no limit).
template <bool kRevert, bool kClamp, class V>
HWY_INLINE void KalmanStep(V y, V t, V r, V c, const StepConsts<V>& k, StepState<V>& s, V& ka,
                           V& kb) {
  const V u = Add(Mul(s.paa, t), s.pab);  // (P Hᵀ)_A
  const V v = Add(Mul(s.pab, t), s.pbb);  // (P Hᵀ)_B
  // F = H P Hᵀ + R ≥ R for any PSD P; the max guards rounding when P is nearly singular.
  const V f = Max(Add(Add(Mul(t, u), v), r), r);
  const V inv_f = Div(k.one, f);
  V e = Sub(y, Add(Mul(s.a, t), s.b));
  if constexpr (kClamp) {
    e = Min(Max(e, Neg(c)), c);
  } else {
    (void)c;
  }
  ka = Mul(Mul(k.alpha, u), inv_f);
  kb = Mul(Mul(k.beta, v), inv_f);
  V an;
  if constexpr (kRevert)
    an = Add(Add(Mul(k.alpha, s.a), k.a_off), Mul(ka, e));
  else
    an = Add(Mul(k.alpha, s.a), Mul(ka, e));
  const V bn = Add(Mul(k.beta, s.b), Mul(kb, e));
  // P − P Hᵀ H P / F rewritten as (R·P + det(P)·n nᵀ)/F, n = [1, −T]: no cancellation of
  // large terms, and positive definite whenever det(P) ≥ 0, which the clamp enforces.
  const V det = Max(Sub(Mul(s.paa, s.pbb), Mul(s.pab, s.pab)), k.zero);
  const V npaa = Add(Mul(k.a2, Mul(Add(det, Mul(r, s.paa)), inv_f)), k.qa);
  const V npab = Mul(k.ab, Mul(Sub(Mul(r, s.pab), Mul(t, det)), inv_f));
  const V npbb = Add(Mul(k.b2, Mul(Add(Mul(Mul(t, t), det), Mul(r, s.pbb)), inv_f)), k.qb);
  s = {an, bn, npaa, npab, npbb};
}

/// The staged update of N pixels: `open` lanes run KalmanStep with the gain reverting by
/// k.a_off and the innovation limited to ±c, then the state guard (a non-finite posterior
/// keeps the prior; A ≥ kMinGain); closed lanes keep their state, or with `predict` run only
/// the prediction x ← Φx (+ a_off), P ← ΦPΦᵀ + Q. K is returned as 0 on closed lanes.
/// kMayPredict = false: `predict` is known to be all false (the prediction is not computed).
template <bool kMayPredict = true, class V, class M>
HWY_INLINE void StagedStep(V y, V t, V r, V c, M open, M predict, const StepConsts<V>& k,
                           StepState<V>& s, V& ka, V& kb) {
  StepState<V> n = s;
  KalmanStep<true, true>(y, t, r, c, k, n, ka, kb);
  const V ga = IfThenElse(IsFinite(n.a), Max(n.a, k.min_gain), s.a);
  const V gb = IfThenElse(IsFinite(n.b), n.b, s.b);
  const auto pfin = And(And(IsFinite(n.paa), IsFinite(n.pab)), IsFinite(n.pbb));
  const V gpaa = IfThenElse(pfin, n.paa, s.paa);
  const V gpab = IfThenElse(pfin, n.pab, s.pab);
  const V gpbb = IfThenElse(pfin, n.pbb, s.pbb);
  if constexpr (kMayPredict) {
    const V pa = IfThenElse(predict, Add(Mul(k.alpha, s.a), k.a_off), s.a);
    const V pb = IfThenElse(predict, Mul(k.beta, s.b), s.b);
    const V ppaa = IfThenElse(predict, Add(Mul(k.a2, s.paa), k.qa), s.paa);
    const V ppab = IfThenElse(predict, Mul(k.ab, s.pab), s.pab);
    const V ppbb = IfThenElse(predict, Add(Mul(k.b2, s.pbb), k.qb), s.pbb);
    s = {IfThenElse(open, ga, pa), IfThenElse(open, gb, pb), IfThenElse(open, gpaa, ppaa),
         IfThenElse(open, gpab, ppab), IfThenElse(open, gpbb, ppbb)};
  } else {
    (void)predict;
    s = {IfThenElse(open, ga, s.a), IfThenElse(open, gb, s.b), IfThenElse(open, gpaa, s.paa),
         IfThenElse(open, gpab, s.pab), IfThenElse(open, gpbb, s.pbb)};
  }
  ka = IfThenElseZero(open, ka);
  kb = IfThenElseZero(open, kb);
}

/// Output of the corrected sample, (y − B)/max(A, kMinGain), bounded to [lo, hi].
template <class V>
HWY_INLINE V CorrectedOut(V y, const StepState<V>& s, const StepConsts<V>& k) {
  return Div(Sub(y, s.b), Max(s.a, k.min_gain));
}

}  // namespace kernel
}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#endif  // include guard
