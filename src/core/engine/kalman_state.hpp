// SPDX-License-Identifier: Apache-2.0
// Internal: the state blocks the Kalman methods share (planes, data-derived parameters, kernel
// constants) and the calibration warm start.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "engine/kalman_kernel.hpp"
#include "framework/state_bounds.hpp"
#include "irnuc/error.hpp"
#include "irnuc/state.hpp"
#include "irnuc/two_point.hpp"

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

/// The filter state x = [A, B] and P: the gain A of the sensor model in (0, 10], the bias B a
/// level, P positive semi-definite with the gain's variance within 10^6 and the bias's within
/// 2^72 DN^2, so that the kernel's products stay within float32.
inline void visit_kalman_planes(StateVisitor& v, Frame<float>& a, Frame<float>& b,
                                Frame<float>& paa, Frame<float>& pab, Frame<float>& pbb) {
  using namespace state_bounds;
  v.learnt("gain", a, Bounds{0, 10, true});
  v.learnt("offset", b, kLevelBounds);
  v.learnt("p-gain", paa, kGainVarBounds);
  v.learnt("p-cross", pab, kLevelBounds);
  v.learnt("p-bias", pbb, kLevelVarBounds);
  v.covariance("p-cross", paa.data(), pab.data(), pbb.data(), pab.pixels());
}

/// The cold start's gain plane before the first frame: A = 1 (the first frame sets the whole
/// start, P included), so that a state saved before it holds a gain a real filter can hold.
inline void fill_unstarted_gain(Frame<float>& a) noexcept {
  std::fill(a.data(), a.data() + a.pixels(), 1.0f);
}

/// The filter constants every Kalman kernel takes (KalmanConsts, StagedConsts): Φ, R, Q, each
/// equal to `want` (what the state's parameters give, or the fresh value before the first
/// frame).
template <class C>
void visit_filter_consts(StateVisitor& v, C& c, const C& want) {
  v.derived("c-alpha", c.alpha, want.alpha, "alpha");
  v.derived("c-beta", c.beta, want.beta, "beta");
  v.derived("c-r", c.r, want.r, "noise-var");
  v.derived("c-q-gain", c.q_a, want.q_a, "q-gain");
  v.derived("c-q-bias", c.q_b, want.q_b, "q-bias");
}

/// An optional parameter's value, NaN while unset (a constant that needs it then matches no
/// stored value).
inline double value_or_nan(const std::optional<double>& v) noexcept {
  return v.value_or(std::numeric_limits<double>::quiet_NaN());
}

/// Φ, R and Q of the kernels from the resolved parameters `p` (as float).
template <class C, class P>
void set_filter_consts(C& c, const P& p) noexcept {
  c.alpha = static_cast<float>(p.alpha);
  c.beta = static_cast<float>(p.beta);
  c.r = static_cast<float>(value_or_nan(p.noise_var));
  c.q_a = static_cast<float>(value_or_nan(p.q_gain));
  c.q_b = static_cast<float>(value_or_nan(p.q_bias));
}

/// The constants of the staged kernel fixed on the first frame (those set per frame and the
/// window pointer are not state), each equal to `want` but the structure reference s2, a
/// median of the first frame: at least the square of half a quantisation step once started,
/// 0 before.
inline void visit_staged_consts(StateVisitor& v, StagedConsts& c, const StagedConsts& want,
                                bool started) {
  visit_filter_consts(v, c, want);
  v.derived("c-revert", c.revert, want.revert, "mean-revert");
  v.derived("c-gate-on-mean", c.gate_on_mean, want.gate_on_mean, "gate-source");
  v.derived("c-predict", c.predict, want.predict, "gate-predict");
  v.derived("c-edge", c.edge, want.edge, "edge-weight");
  v.derived("c-gate-structure", c.gate_structure, want.gate_structure, "gate-structure");
  v.scalar("c-s2", c.s2,
           started ? Bounds{0.25, state_bounds::kLevelVar} : Bounds::equal(0, "a fresh corrector"));
  v.derived("c-clamp", c.clamp, want.clamp, "innovation-limit*sqrt(noise-var)");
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
  /// DataError when a loaded level is no frame-0 level of this input: farther from the
  /// frame's samples than their span plus 2^20 (a state that does not belong to the input).
  AnyConstView apply(AnyConstView in) {
    if (c == 0.0f) return in;
    if (shifted.width() != in.width || shifted.height() != in.height)
      shifted = Frame<float>(in.width, in.height);
    if (in.type != PixelType::f32)
      throw DataError("the state's input-level " + std::to_string(c) +
                      " is for float input outside [0, 2^20], the input is integer");
    const ConstView<float> v = in.as<float>();
    float mn = HUGE_VALF, mx = -HUGE_VALF;
    for (int y = 0; y < in.height; ++y)
      for (int x = 0; x < in.width; ++x) {
        const float s = v(x, y);
        mn = s < mn ? s : mn;
        mx = s > mx ? s : mx;
      }
    const float span = mx - mn;
    if (!(c >= mn - span - kMaxUnshifted && c <= mx + span + kMaxUnshifted))
      throw DataError("the state's input-level " + std::to_string(c) +
                      " is far from this input's samples (" + std::to_string(mn) + " .. " +
                      std::to_string(mx) + "): the state is not of this input");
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
