// SPDX-License-Identifier: Apache-2.0
// `kalman-robust`: the default method. The paper's per-pixel Kalman filter on the shared staged
// kernel with a structure-aware motion gate, flat-window updates, a gain reverting to 1,
// edge-aware observation noise, a state guard, a bounded output and the destriping stage
// (docs/methods.md).
#pragma once

#include <optional>

#include "irnuc/kalman.hpp"

namespace irnuc {

/// Parameters of `kalman-robust`: the filter's, `mask` and `threads` as for `kalman`, then its
/// own; unset optionals are derived from the first frames (see table() and docs/methods.md).
struct KalmanRobustParams : KalmanFilterParams {
  int mask = 17;  ///< local-mean window side 2r+1, odd, 1..127 pixels
  /// Temporal gate g (DN of pixel noise): a pixel updates only when its local mean T moved by
  /// more than g/√(window pixels) since its last update. 0 disables. Default 4·σ_t (kalman-dg's
  /// rule).
  std::optional<double> gate;
  /// Edge weight c: R_eff = R + c·max(0, var_w(Y) − s2), s2 = max(s², median var_w(Y₀)).
  /// 0 disables.
  double edge_weight = 12.0;
  /// Structure term of the gate: the threshold on T grows by gate_structure·√max(0, var_w(Y) − s2).
  double gate_structure = 0.15;
  /// Share of gate openings in the previous frame above which the frame counts as moving: then
  /// pixels with a flat window update even if their T did not move.
  double motion_fraction = 0.1;
  /// A window is flat when var_w(Y) − s2 ≤ flat_structure·s2.
  double flat_structure = 1.5;
  /// R is scaled by this on the first frame.
  double first_noise_scale = 0.25;
  /// The edge weight is scaled by this on the first frame.
  double first_edge_scale = 0.2;
  /// Innovation limit: |Y − (A T + B)| is clamped to ±limit·√R before the update. 0 disables.
  double innovation_limit = 0.0;
  /// Smallest half-width kept near the image border (≥ mask/2: the paper's clipped window).
  int border_radius = 6;
  /// Destriping stage rate λ (as kalman-dg). 0 disables.
  double destripe = 0.05;
  /// The destriping stage also removes row stripes.
  bool destripe_rows = true;
  int threads = 0;  ///< worker threads, 0 = all hardware threads

  /// The parameter table of `kalman-robust` (kalman's parameters, then its own).
  /// make_corrector("kalman-robust", …) builds it: 7 float planes (A, B, P_AA, P_AB, P_BB, Y_ref,
  /// T_ref), two float scratch planes, per-thread row scratch and the destriping stage's line
  /// vectors, all allocated then (plus one plane for the first frame, released after it).
  /// process() is O(W·H) per frame, independent of the mask, allocation-free, SIMD and threaded
  /// over row bands.
  static const ParamTable<KalmanRobustParams>& table();
};

}  // namespace irnuc
