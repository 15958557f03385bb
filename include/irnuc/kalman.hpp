// SPDX-License-Identifier: Apache-2.0
// The paper's method: per-pixel Kalman filter of gain and bias (Sobarzo & Torres, eqs 1–7).
#pragma once

#include <optional>
#include <vector>

#include "irnuc/corrector.hpp"

namespace irnuc {

/// Parameters of the `kalman` method. Unset optionals are derived from the first frame
/// (see docs/methods.md, "Defaults derived from the data").
struct KalmanParams {
  int mask = 21;                     ///< local-mean window side 2r+1, odd, 1..127 pixels
  double alpha = 0.9999;             ///< gain drift (Gauss–Markov) parameter, 0.9 ≤ α ≤ 1
  double beta = 0.9999;              ///< bias drift parameter, 0.9 ≤ β ≤ 1
  std::optional<double> gain_sigma;  ///< σ_A: prior std of the gain (unitless), > 0
  std::optional<double> bias_sigma;  ///< σ_B: prior std of the bias (DN), > 0
  std::optional<double> noise_var;   ///< R: observation noise variance (DN²), > 0
  std::optional<double> q_gain;      ///< Q_AA, default (1−α²)σ_A²
  std::optional<double> q_bias;      ///< Q_BB, default (1−β²)σ_B²
  int threads = 0;                   ///< worker threads, 0 = all hardware threads
  int probe_x = -1, probe_y = -1;    ///< probe pixel for diagnostics, -1 = none

  /// The parameter table of the `kalman` method (drives the registry, CLI and Python).
  static const ParamTable<KalmanParams>& table();
};

/// The values an "auto" rule derives from a frame (exposed for tests and reports).
struct KalmanAuto {
  double gain_sigma, bias_sigma, noise_var;
};
/// Derives σ_A, σ_B and R from one raw frame with the local mean of the given mask:
/// with D = Y − T (eq. 4 residual), s = 1.4826·MAD(D) and m = mean(T):
/// σ_B = s, σ_A = s / |m| (clamped to [1e-3, 1]), R = s². Cost O(W·H log) once.
KalmanAuto kalman_auto_params(AnyConstView frame, int mask);

/// The `kalman` corrector. Memory: 5 float32 state planes; process() is O(W·H) per frame,
/// independent of the mask size, allocation-free.
class KalmanCorrector final : public Corrector {
 public:
  KalmanCorrector(int width, int height, const KalmanParams& params);
  ~KalmanCorrector() override;
  Diagnostics diagnostics() const override { return diag_; }
  CorrectorState state() const override;
  std::string name() const override { return "kalman"; }
  ParamMap effective_params() const override;
  const KalmanParams& params() const noexcept { return p_; }
  void warm_start(const Calibration& cal) override;

 private:
  void step(AnyConstView in, FrameView<float> out) override;
  void visit_state(StateVisitor& v) override;
  void state_loaded() override;
  void learnt_planes(LearntPlanes& planes) override;
  struct Impl;
  KalmanParams p_;
  std::unique_ptr<Impl> impl_;
  Diagnostics diag_;
};

}  // namespace irnuc
