// SPDX-License-Identifier: Apache-2.0
// Internal: the state blocks the Kalman methods share (planes, data-derived parameters, kernel
// constants) and the calibration warm start.
#pragma once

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

}  // namespace irnuc::detail
