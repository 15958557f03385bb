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
  v.plane("gain", a);
  v.plane("offset", b);
  v.plane("p-gain", paa);
  v.plane("p-cross", pab);
  v.plane("p-bias", pbb);
}

/// The constants of the staged kernel fixed on the first frame (those set per frame and the
/// window pointer are not state).
inline void visit_staged_consts(StateVisitor& v, StagedConsts& c) {
  v.scalar("c-alpha", c.alpha);
  v.scalar("c-beta", c.beta);
  v.scalar("c-r", c.r);
  v.scalar("c-q-gain", c.q_a);
  v.scalar("c-q-bias", c.q_b);
  v.scalar("c-revert", c.revert);
  v.scalar("c-gate-on-mean", c.gate_on_mean);
  v.scalar("c-predict", c.predict);
  v.scalar("c-edge", c.edge);
  v.scalar("c-gate-structure", c.gate_structure);
  v.scalar("c-s2", c.s2);
  v.scalar("c-clamp", c.clamp);
}

/// The whole state of a staged-kernel method (kalman-dg, kalman-robust): `m` is its Impl (with
/// initialised, a, b, paa, pab, pbb, yref, tref, consts and destriper), `p` its parameters.
template <class Impl, class P>
void visit_staged_method(StateVisitor& v, Impl& m, P& p, double& updated_fraction) {
  v.scalar("initialised", m.initialised);
  visit_kalman_auto(v, p);
  v.scalar("gate", p.gate);
  visit_kalman_planes(v, m.a, m.b, m.paa, m.pab, m.pbb);
  v.plane("y-ref", m.yref);
  v.plane("t-ref", m.tref);
  visit_staged_consts(v, m.consts);
  v.scalar("updated-fraction", updated_fraction);
  m.destriper->visit_state(v);
}

/// After a load: the kernel's window pointer is set with the constants on the first frame.
template <class Impl>
void staged_state_loaded(Impl& m) noexcept {
  if (m.initialised) m.consts.win = &m.win;
}

/// Refuses a warm start on a started corrector or of another shape.
inline void check_warm_start(const std::string& method, long long frames, int w, int h,
                             const Calibration& cal) {
  if (frames > 0) throw InvalidArgument(method + ": a warm start must come before the first frame");
  if (cal.gain.width() != w || cal.gain.height() != h || cal.offset.width() != w ||
      cal.offset.height() != h)
    throw InvalidArgument(method + ": the calibration is " + std::to_string(cal.gain.width()) +
                          "x" + std::to_string(cal.gain.height()) + ", frames are " +
                          std::to_string(w) + "x" + std::to_string(h));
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
