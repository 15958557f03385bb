// SPDX-License-Identifier: Apache-2.0
// `kalman-dg`: the paper's per-pixel Kalman filter with de-ghosting (temporal gate), mean-reverting
// drift, edge-aware observation noise and a border-symmetric local mean (docs/methods.md).
#pragma once

#include <optional>

#include "irnuc/kalman.hpp"

namespace irnuc {

/// Parameters of `kalman-dg`: the filter's and `mask` as for `kalman`, then its own; unset
/// optionals are derived from the first frames (see table() and docs/methods.md).
struct KalmanDgParams : KalmanFilterParams {
  int mask = 21;  ///< local-mean window side 2r+1, odd, 1..127 pixels
  /// Temporal gate g (DN, on the scale of the pixel's temporal noise): a pixel updates only when
  /// |Y − Y_ref| > g (gate_on_mean false) or |T − T_ref| > g/√(window pixels) (true), the refs
  /// being the values at its last update. 0 disables. Default 4·σ_t, σ_t the temporal noise
  /// estimated from frames 0–1.
  std::optional<double> gate;
  /// The gate watches the local mean T (true: scene motion, with per-pixel noise and drift
  /// averaged out) or the pixel Y (false).
  bool gate_on_mean = true;
  /// Gated pixels still run the prediction (state reverts, P grows by Q) when true; frozen when
  /// false.
  bool gate_predict = false;
  /// Gauss–Markov mean: the gain reverts to 1 (true) instead of 0 (the paper, false).
  bool mean_revert = true;
  /// Edge weight c: R_eff = R + c·max(0, var_w(Y) − s²), var_w the window variance of the raw
  /// frame and s² its robust first-frame residual variance. 0 disables.
  double edge_weight = 1.0;
  /// Smallest half-width kept near the image border: the window shrinks symmetrically towards
  /// the border down to this radius, then is clipped (≥ mask/2 reproduces the paper's clipping).
  int border_radius = 2;
  /// Destriping stage rate λ: per-column offsets S_x track the output's column means minus their
  /// 9-tap moving average, S ← S + λ·f·HP(M − S) with f the gate's updated fraction, and are
  /// subtracted from the output. 0 disables.
  double destripe = 0.005;
  /// The destriping stage also removes row stripes (per-row offsets, same rule).
  bool destripe_rows = false;

  /// The parameter table of `kalman-dg` (kalman's parameters but threads, then its own).
  /// make_corrector("kalman-dg", …) builds it: 7 float planes (A, B, P_AA, P_AB, P_BB, Y_ref,
  /// T_ref), two float scratch planes and the destriping stage's line vectors, all allocated
  /// then. process() is O(W·H) per frame, independent of the mask, allocation-free, SIMD, on
  /// row bands over every hardware thread (the method has no `threads` parameter).
  static const ParamTable<KalmanDgParams>& table();
};

}  // namespace irnuc
