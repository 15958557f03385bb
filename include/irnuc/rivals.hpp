// SPDX-License-Identifier: Apache-2.0
// The rival scene-based NUC methods the paper's filter is compared against: constant statistics,
// Scribner's LMS (optionally with Torres' adaptive rate), Hardie's gated LMS and the temporal
// high-pass. Equations, parameters and citations: docs/methods.md, "Rival methods".
#pragma once

#include <optional>

#include "irnuc/corrector.hpp"

namespace irnuc {

// The parameters of the four methods, built by make_corrector() (irnuc/corrector.hpp). Memory
// and cost: cs 2 double + 2 float planes, two O(W·H) passes; lms 6 float planes (+1 for the
// adaptive rate, +1 scratch when an "auto" parameter is derived), O(W·H) per frame; gated-lms as
// lms plus the Gaussian scratch and the gate reference, O(W·H·mask) per frame (separable
// Gaussian); highpass 1 double + 2 float planes, two O(W·H) passes. All allocate everything when
// built and nothing per frame. All four report state() in the sensor-model convention of
// CorrectorState: out = (Y − bias)/gain for the frame that comes next (for cs and highpass: the
// frame just processed), so one consumer can compare every method's planes against a true gain
// and bias; gated-lms reports the diagnostic "updated-fraction".

// ---------------------------------------------------------------------------------------------
// cs — constant statistics (Harris & Chiang 1997)

/// Parameters of `cs`.
struct CsParams {
  /// Time constant N (frames) of the recursive temporal mean and mean absolute deviation:
  /// weight 1/min(k, N) for frame k, i.e. a running mean for the first N frames, then an
  /// exponential window. 1 ≤ N ≤ 1e9.
  double window = 1000;
  /// Largest correction gain s̄/s: a detector whose deviation s is below s̄/max_gain (nearly
  /// stuck, dead, saturated) is corrected with gain max_gain, so a blip on it is amplified at
  /// most that much. 1 ≤ max_gain ≤ 1000.
  double max_gain = 4;

  /// The parameter table (drives the registry, CLI and Python).
  static const ParamTable<CsParams>& table();
};

// ---------------------------------------------------------------------------------------------
// lms — Scribner's neural-network / LMS NUC, optional Torres adaptive learning rate

/// Parameters of `lms`. Optionals left unset are derived from the first frame.
struct LmsParams {
  double rate = 0.01;             ///< learning rate η on normalised data, 1e-9 ≤ η ≤ 0.5
  bool four_neighbor = true;      ///< desired image = mean of the 4 nearest neighbours (Scribner)
  int mask = 3;                   ///< otherwise: box-mean window side, odd, 3..127 pixels
  bool adaptive = false;          ///< Torres et al. 2003 rate η/(1 + σ²_local/V)
  int var_mask = 3;               ///< window side of the local variance σ²_local, odd, 3..127
  std::optional<double> var_ref;  ///< V (DN²), the variance that halves the rate; > 0
  std::optional<double> scale;    ///< S (DN), the data scale Y is divided by; > 0

  /// The parameter table (drives the registry, CLI and Python).
  static const ParamTable<LmsParams>& table();
};

/// Parameters of `gated-lms`. Optionals left unset are derived from the first frame.
struct GatedLmsParams {
  double rate = 0.05;               ///< step K on normalised data, 1e-9 ≤ K ≤ 0.5
  double sigma = 5.0;               ///< Gaussian σ of the desired-image filter, 0.1..50 pixels
  int mask = 21;                    ///< Gaussian support side, odd, 3..127 pixels
  std::optional<double> threshold;  ///< gate T (DN of the desired image), ≥ 0
  bool gate_since_update = true;    ///< compare with the desired value at the last update
                                    ///< (true) or at the previous frame (false)
  bool adaptive = true;             ///< Torres rate K/(1 + σ²_local/V)
  int var_mask = 3;                 ///< window side of σ²_local, odd, 3..127
  std::optional<double> var_ref;    ///< V (DN²); > 0
  std::optional<double> scale;      ///< S (DN); > 0

  /// The parameter table (drives the registry, CLI and Python).
  static const ParamTable<GatedLmsParams>& table();
};

// ---------------------------------------------------------------------------------------------
// highpass — temporal high-pass (Scribner et al. 1990)

/// Parameters of `highpass`.
struct HighpassParams {
  /// Low-pass time constant M (frames): f_k = Y_k/M + (1 − 1/M) f_{k−1} (weight 1/k while
  /// k < M). 1 ≤ M ≤ 1e9.
  double time_constant = 300;

  /// The parameter table (drives the registry, CLI and Python).
  static const ParamTable<HighpassParams>& table();
};

}  // namespace irnuc
