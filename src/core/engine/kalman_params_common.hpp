// SPDX-License-Identifier: Apache-2.0
// Internal: the parameters the Kalman methods share, declared once for any struct with the
// KalmanParams field names, and their derived defaults.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <string>

#include "irnuc/error.hpp"
#include "irnuc/params.hpp"

namespace irnuc::detail {

/// Adds mask, alpha, beta, gain-sigma, bias-sigma, noise-var, q-gain and q-bias, bound to the
/// fields of the same names in P.
template <class P>
void add_kalman_common(ParamTable<P>& t) {
  t.add("mask", &P::mask, 1, 127,
        "local-mean window side 2r+1 in pixels (eq. 4); larger suits stronger nonuniformity and "
        "finer scenes, smaller follows the scene better")
      .odd();
  t.add("alpha", &P::alpha, 0.9, 1.0,
        "gain drift parameter of the Gauss-Markov model (Phi diagonal); close to but below 1");
  t.add("beta", &P::beta, 0.9, 1.0, "bias drift parameter (Phi diagonal); close to but below 1");
  t.add("gain-sigma", &P::gain_sigma, 1e-6, 10.0,
        "prior standard deviation of the gain, sigma_A (unitless); P0 = diag(sigma_A^2, sigma_B^2)",
        "s / abs(mean T) of the first frame, clamped to [0.001, 1] (s: robust std of Y - T)");
  t.add("bias-sigma", &P::bias_sigma, 1e-6, 1e7,
        "prior standard deviation of the bias, sigma_B (DN)",
        "s = 1.4826 * MAD(Y - T) of the first frame");
  t.add("noise-var", &P::noise_var, 1e-6, 1e14,
        "observation noise variance R (DN^2): readout noise plus the error of the local mean as "
        "irradiance estimate",
        "s^2 of the first frame");
  t.add("q-gain", &P::q_gain, 0.0, 1e3, "process noise variance of the gain, Q_AA",
        "(1 - alpha^2) * sigma_A^2");
  t.add("q-bias", &P::q_bias, 0.0, 1e14, "process noise variance of the bias, Q_BB (DN^2)",
        "(1 - beta^2) * sigma_B^2");
}

/// Adds `threads`, bound to P::threads (shared by the methods that take it).
template <class P>
void add_threads(ParamTable<P>& t) {
  t.add("threads", &P::threads, 0, 256, "worker threads; 0 uses every hardware thread").shared();
}

/// Adds kalman-dg's border-symmetric window and destriping stage parameters (border-radius,
/// destripe, destripe-rows), bound to the fields of the same names in P.
template <class P>
void add_border_and_destripe(ParamTable<P>& t) {
  t.add("border-radius", &P::border_radius, 0.0, 63.0,
        "near the image border the window shrinks symmetrically down to this half-width, "
        "then is clipped; >= mask/2 is the paper's clipped window");
  t.add("destripe", &P::destripe, 0.0, 1.0,
        "rate lambda of the destriping stage: a recursive average of the output's "
        "column (and row) means minus their 9-tap moving average, updated with weight "
        "lambda * (updated fraction) so only a moving scene teaches it; 0 disables");
  t.flag("destripe-rows", &P::destripe_rows,
         "1: the destriping stage also removes row stripes; 0: columns only")
      .used_if([](const P& p) { return p.destripe > 0; }, "when destripe = 0");
}

/// The table of a staged Kalman method (kalman-dg, kalman-robust): kalman's parameters (with
/// `threads` when P has it), the method's own ones added by own(table), then the window and
/// destriping ones.
template <class P, class F>
ParamTable<P> staged_kalman_table(F&& own) {
  ParamTable<P> t;
  add_kalman_common(t);
  if constexpr (requires { &P::threads; }) add_threads(t);
  own(t);
  add_border_and_destripe(t);
  return t;
}

/// The kalman family's derived defaults: from s (1.4826·MAD of Y − T on frame 0, DN, already
/// floored at 0.5) and the frame's mean local mean, fills the unset gain-sigma (s/|mean T|,
/// clamped to [1e-3, 1]), bias-sigma (s), noise-var (s²), q-gain ((1 − α²)σ_A²) and q-bias
/// ((1 − β²)σ_B²) of `p`.
template <class P>
void resolve_kalman_auto(P& p, double s, double mean_t) {
  const double sa =
      p.gain_sigma.value_or(std::clamp(s / std::max(std::fabs(mean_t), 1.0), 1e-3, 1.0));
  const double sb = p.bias_sigma.value_or(s);
  p.gain_sigma = sa;
  p.bias_sigma = sb;
  p.noise_var = p.noise_var.value_or(s * s);
  if (!p.q_gain) p.q_gain = (1.0 - p.alpha * p.alpha) * sa * sa;
  if (!p.q_bias) p.q_bias = (1.0 - p.beta * p.beta) * sb * sb;
}

/// The filter's start, x0 = [1, 0] and P0 = diag(σ_A², σ_B²), over n pixels of each plane.
inline void reset_kalman_state(float* a, float* b, float* paa, float* pab, float* pbb,
                               std::size_t n, double sigma_a, double sigma_b) noexcept {
  std::fill(a, a + n, 1.0f);
  std::fill(b, b + n, 0.0f);
  std::fill(paa, paa + n, static_cast<float>(sigma_a * sigma_a));
  std::fill(pab, pab + n, 0.0f);
  std::fill(pbb, pbb + n, static_cast<float>(sigma_b * sigma_b));
}

}  // namespace irnuc::detail
