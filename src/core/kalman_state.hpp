// SPDX-License-Identifier: Apache-2.0
// Internal: the state blocks the Kalman methods share (planes, data-derived parameters, kernel
// constants) and the calibration warm start.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "irnuc/error.hpp"
#include "irnuc/state.hpp"
#include "irnuc/two_point.hpp"
#include "kalman_kernel.hpp"

namespace irnuc::detail {

/// The data-derived parameters every Kalman method resolves on its first frame.
template <class P>
void visit_kalman_auto(StateVisitor& v, P& p) {
  v.scalar("gain-sigma", p.gain_sigma);
  v.scalar("bias-sigma", p.bias_sigma);
  v.scalar("noise-var", p.noise_var);
  v.scalar("q-gain", p.q_gain);
  v.scalar("q-bias", p.q_bias);
}

/// The filter state x = [A, B] and P.
inline void visit_kalman_planes(StateVisitor& v, Frame<float>& a, Frame<float>& b,
                                Frame<float>& paa, Frame<float>& pab, Frame<float>& pbb) {
  v.learnt("gain", a);
  v.learnt("offset", b);
  v.learnt("p-gain", paa);
  v.learnt("p-cross", pab);
  v.learnt("p-bias", pbb);
}

/// The filter constants every Kalman kernel takes (KalmanConsts, StagedConsts): Φ, R, Q.
template <class C>
void visit_filter_consts(StateVisitor& v, C& c) {
  v.scalar("c-alpha", c.alpha);
  v.scalar("c-beta", c.beta);
  v.scalar("c-r", c.r);
  v.scalar("c-q-gain", c.q_a);
  v.scalar("c-q-bias", c.q_b);
}

/// The constants of the staged kernel fixed on the first frame (those set per frame and the
/// window pointer are not state).
inline void visit_staged_consts(StateVisitor& v, StagedConsts& c) {
  visit_filter_consts(v, c);
  v.scalar("c-revert", c.revert);
  v.scalar("c-gate-on-mean", c.gate_on_mean);
  v.scalar("c-predict", c.predict);
  v.scalar("c-edge", c.edge);
  v.scalar("c-gate-structure", c.gate_structure);
  v.scalar("c-s2", c.s2);
  v.scalar("c-clamp", c.clamp);
}

/// Overwrites the cold start x0 = [1, 0], P0 = diag(σ_A², σ_B²) with the calibration's model
/// (Y = A·X + B with X = gain·Y + offset: A = 1/gain, B = −offset/gain) and P0 scaled by
/// kWarmStartVariance, for pixels with a usable gain.
inline void apply_warm_start(const Calibration& cal, float* a, float* b, float* paa, float* pbb,
                             std::size_t n) noexcept {
  const float* g = cal.gain.data();
  const float* o = cal.offset.data();
  const float k = static_cast<float>(kWarmStartVariance);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(g[i] > 1e-6f) || !std::isfinite(g[i]) || !std::isfinite(o[i])) continue;
    a[i] = 1.0f / g[i];
    b[i] = -o[i] / g[i];
    paa[i] *= k;
    pbb[i] *= k;
  }
}

/// The level the kalman filters subtract from float input whose level breaks their float32
/// numerics, and add back to the output. The paper's model Y = A·T + B holds for Y − c with
/// T − c and B + c·(A − 1): an input shifted by c is the same scene with a bias pattern c·(A − 1),
/// which the prior derived from frame 0 (σ_A = s/|mean T|, σ_B = s) cannot describe when mean T
/// is near 0 (σ_A clamps to 1: A wanders to 0 and the output to 100× the input) or huge (float32
/// e = Y − (A·T + B) rounds away the signal). The filter therefore runs on the frame moved into
/// the paper's domain: c = 0 (no change at all) for u8/u16 and for float frames within
/// [0, 2^20]; otherwise c is the low end (0.1 % quantile) of frame 0, so the filter sees
/// 0…range as it would the same scene from an unsigned camera.
struct InputLevel {
  float c = 0;
  Frame<float> shifted;  ///< the frame minus c (allocated only when c ≠ 0)

  /// Frame 0: fixes c from `in` (finite samples; the input guard replaced the others). Frames
  /// within [0, 2^20] allocate nothing; others use `shifted` for the quantiles.
  void choose(AnyConstView in) {
    c = 0;
    if (in.type != PixelType::f32) return;
    const ConstView<float> v = in.as<float>();
    float mn = HUGE_VALF, mx = -HUGE_VALF;
    for (int y = 0; y < in.height; ++y)
      for (int x = 0; x < in.width; ++x) {
        const float s = v(x, y);
        if (!std::isfinite(s)) continue;
        mn = std::min(mn, s);
        mx = std::max(mx, s);
      }
    if (!(mn < 0.0f || mx > kMaxUnshifted)) return;
    shifted = Frame<float>(in.width, in.height);
    float* vals = shifted.data();
    std::size_t n = 0;
    for (int y = 0; y < in.height; ++y)
      for (int x = 0; x < in.width; ++x)
        if (std::isfinite(v(x, y))) vals[n++] = v(x, y);
    const std::size_t k = n / 1000;
    std::nth_element(vals, vals + k, vals + n);
    const float lo = vals[k];
    std::nth_element(vals, vals + (n - 1 - k), vals + n);
    const float hi = vals[n - 1 - k];
    if (lo < 0.0f || hi > kMaxUnshifted) c = lo;
  }
  /// The frame the filter sees: `in` itself, or in − c.
  AnyConstView apply(AnyConstView in) {
    if (c == 0.0f) return in;
    if (shifted.width() != in.width || shifted.height() != in.height)
      shifted = Frame<float>(in.width, in.height);
    const ConstView<float> v = in.as<float>();
    for (int y = 0; y < in.height; ++y) {
      float* d = shifted.data() + static_cast<std::size_t>(y) * in.width;
      for (int x = 0; x < in.width; ++x) d[x] = v(x, y) - c;
    }
    return shifted.view();
  }
  /// Adds c back to the output.
  void restore(FrameView<float> out) const noexcept {
    if (c == 0.0f) return;
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) out(x, y) += c;
  }
  /// A warm start's bias, calibrated on the raw input, in the shifted frame: B + c·(A − 1).
  void shift_bias(const float* a, float* b, std::size_t n) const noexcept {
    if (c == 0.0f) return;
    for (std::size_t i = 0; i < n; ++i) b[i] += c * (a[i] - 1.0f);
  }
  /// After a state load: refuses a level no input could have given (the state loader's bound
  /// on offsets, 2^36 DN).
  void check_loaded() const {
    if (!(std::fabs(c) <= 68719476736.0f))
      throw DataError("the state's input-level " + std::to_string(c) +
                      " is not a finite level within +-2^36 DN");
  }
  static constexpr float kMaxUnshifted = 1048576.0f;  // 2^20: float32 steps of 1/8 DN
};

}  // namespace irnuc::detail
