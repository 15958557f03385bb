// SPDX-License-Identifier: Apache-2.0
// Parameters of the paper's method `kalman` (per-pixel Kalman filter of gain and bias, Sobarzo &
// Torres, eqs 1–7) and the filter parameters the Kalman family shares. Built by
// make_corrector("kalman", …) (irnuc/corrector.hpp); 5 float32 state planes, O(W·H) per frame
// independent of the mask, threaded, allocation-free.
#pragma once

#include <optional>

#include "irnuc/corrector.hpp"
#include "irnuc/params.hpp"

namespace irnuc {

/// The filter parameters of the Kalman family (`kalman`, `kalman-dg`, `kalman-robust`), with
/// the meaning `kalman` gives them. Unset optionals are derived from the first frame (see
/// docs/methods.md, "Defaults derived from the data").
struct KalmanFilterParams {
  double alpha = 0.9999;             ///< gain drift (Gauss–Markov) parameter, 0.9 ≤ α ≤ 1
  double beta = 0.9999;              ///< bias drift parameter, 0.9 ≤ β ≤ 1
  std::optional<double> gain_sigma;  ///< σ_A: prior std of the gain (unitless), > 0
  std::optional<double> bias_sigma;  ///< σ_B: prior std of the bias (DN), > 0
  std::optional<double> noise_var;   ///< R: observation noise variance (DN²), > 0
  std::optional<double> q_gain;      ///< Q_AA, default (1−α²)σ_A²
  std::optional<double> q_bias;      ///< Q_BB, default (1−β²)σ_B²
  int probe_x = -1, probe_y = -1;    ///< probe pixel for diagnostics, -1 = none
};

/// Parameters of the `kalman` method.
struct KalmanParams : KalmanFilterParams {
  int mask = 21;    ///< local-mean window side 2r+1, odd, 1..127 pixels
  int threads = 0;  ///< worker threads, 0 = all hardware threads

  /// The parameter table of the `kalman` method (drives the registry, CLI and Python).
  static const ParamTable<KalmanParams>& table();
};

}  // namespace irnuc
