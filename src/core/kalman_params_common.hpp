// Internal: the parameters `kalman` and `kalman-dg` share, declared once for any struct with
// the KalmanParams field names.
#pragma once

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

}  // namespace irnuc::detail
