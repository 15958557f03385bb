// SPDX-License-Identifier: Apache-2.0
// Internal: what the staged Kalman methods (kalman-dg, kalman-robust) share around the kernel:
// their state, its start on frame 0, the banded, threaded run of staged_band and the destriping
// post stage.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/kalman_params_common.hpp"
#include "engine/kalman_rules.hpp"
#include "engine/kalman_state.hpp"
#include "framework/state_bounds.hpp"
#include "framework/thread_pool.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/state.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc {
struct KalmanDgParams;
struct KalmanRobustParams;
}  // namespace irnuc

namespace irnuc::detail {

/// The staged kernel's constants that the first frame fixes from the resolved parameters of
/// kalman-dg or kalman-robust (defined with each method), the others as in StagedConsts{}; s2
/// (from the first frame's data) is left 0.
StagedConsts staged_consts(const KalmanDgParams& p) noexcept;
StagedConsts staged_consts(const KalmanRobustParams& p) noexcept;

/// Totals of one frame of the staged kernel.
struct StagedTotals {
  double p_a = 0, p_b = 0, k_a = 0, k_b = 0;
  long updated = 0;
  float y_lo = HUGE_VALF, y_hi = -HUGE_VALF;  ///< range of the observations
};

/// Runs staged_band over row bands on a persistent pool (threads ≤ 0: every hardware thread).
/// Scratch is allocated in the constructor; run() is allocation-free. Totals are reduced in row
/// order, so they do not depend on the band split.
class StagedRunner {
 public:
  /// With `column_sums`, the bands do not depend on the thread count and run() keeps each band's
  /// per-column output sums (column_partials()), so sums over them are reproducible.
  StagedRunner(int width, int height, int radius, bool squares, int threads,
               bool column_sums = false);
  ~StagedRunner();
  StagedTotals run(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                   const StagedPlanes& s, const StagedConsts& c) noexcept;
  /// Calls f(y0, y1, band) on every band in parallel (for the methods' own per-pixel passes).
  template <class F>
  void for_bands(F&& f) noexcept {
    auto band = [&](int b, int) noexcept {
      f(static_cast<int>(static_cast<long long>(b) * height_ / bands_),
        static_cast<int>(static_cast<long long>(b + 1) * height_ / bands_), b);
    };
    if (!pool_) {
      for (int b = 0; b < bands_; ++b) band(b, 0);
      return;
    }
    pool_->run(bands_, band);
  }
  /// Calls f(i0, i1) on `bands()` parts of [0, n) in parallel.
  template <class F>
  void for_parts(int n, F&& f) noexcept {
    auto part = [&](int b, int) noexcept {
      f(static_cast<int>(static_cast<long long>(b) * n / bands_),
        static_cast<int>(static_cast<long long>(b + 1) * n / bands_));
    };
    if (!pool_) {
      part(0, 0);
      for (int b = 1; b < bands_; ++b) part(b, 0);
      return;
    }
    pool_->run(bands_, part);
  }
  int bands() const noexcept { return bands_; }
  /// The per-row sums of the last run().
  const StagedRowSums* rows() const noexcept { return rows_.data(); }
  /// bands() × width per-column output sums of the last run() (column_sums only, else null).
  const double* column_partials() const noexcept { return cols_.empty() ? nullptr : cols_.data(); }

 private:
  int width_, height_, bands_ = 1;
  std::vector<double> cols_;
  std::vector<KalmanWorkspace> ws_;
  std::vector<StagedRowSums> rows_;
  std::unique_ptr<ThreadPool> pool_;
};

/// The destriping post stage: per-column (and optionally per-row) offsets S subtracted from the
/// output, S ← S + λ·w·HP(M − S) with M the output's line means, HP the 9-tap centred
/// detrending, w = clamp((f − 0.05)/0.95, 0, 1) from the share f of updated pixels, then
/// S ← S − mean(S). Allocated in the constructor.
class Destriper {
 public:
  Destriper(int width, int height);
  /// Learns from `out` (when f > 0.05 and `learn`) and subtracts S from it, then clamps the
  /// result to [lo, hi]. The passes run on `runner`'s threads; every column and row mean is
  /// summed in the same order as on one thread, so the result does not depend on the split.
  /// With `row_sums` (the kernel's per-row output sums) and `col_partials` (`parts` × width
  /// per-band column sums), the line means come from them instead of passes over the output.
  void apply(FrameView<float> out, double f, bool learn, double rate, bool rows,
             StagedRunner& runner, float lo = -HUGE_VALF, float hi = HUGE_VALF,
             const StagedRowSums* row_sums = nullptr, const double* col_partials = nullptr,
             int parts = 0) noexcept;
  /// The learnt column and row offsets S (the rest is scratch): levels, zero-mean.
  void visit_state(StateVisitor& v) {
    v.plane("destripe-columns", scol_, state_bounds::kLevelBounds);
    v.plane("destripe-rows", srow_, state_bounds::kLevelBounds);
  }
  /// S = 0, as allocated.
  void reset() noexcept;

 private:
  std::vector<double> scol_, srow_, mcol_, mrow_, pre_;
  std::vector<float> scol_f_;  // S of the columns as float, for the subtraction pass
};

/// The complete mutable state of a staged method.
struct StagedState {
  bool initialised = false;
  Frame<float> a, b, paa, pab, pbb;  // the filter: x = [A, B] and P
  Frame<float> yref, tref;           // Y and T at each pixel's last update (the gate's references)
  StagedConsts consts{};
  double updated_fraction = 0;  // share of pixels updated in the last frame
  std::unique_ptr<Destriper> destriper;
  InputLevel level;  // c subtracted from the input (kalman_state.hpp; kalman-dg), fixed on frame 0

  /// Allocates the planes and the destriping stage for width×height.
  void allocate(int width, int height);
  /// The blocks, in the saved-state order; P is the method's parameters (derived values and
  /// the gate are state).
  template <class P>
  void visit(StateVisitor& v, P& p) {
    v.started("initialised", initialised);
    visit_kalman_auto(v, p);
    v.scalar("gate", p.gate);
    visit_kalman_planes(v, a, b, paa, pab, pbb);
    v.learnt("y-ref", yref, state_bounds::kLevelBounds);
    v.learnt("t-ref", tref, state_bounds::kLevelBounds);
    visit_staged_consts(v, consts, initialised ? staged_consts(p) : StagedConsts{}, initialised);
    v.scalar("updated-fraction", updated_fraction, state_bounds::kShareBounds);
    destriper->visit_state(v);
    v.scalar("input-level", level.c, state_bounds::kLevelBounds);
  }
  /// Frame 0: the kalman auto rules from s and mean T (frame0_scale), the cold start, the
  /// constants from the parameters (staged_consts) and the window, every other block as
  /// allocated (a loaded state that had not started behaves like a fresh one); then the warm
  /// start, when given.
  template <class P>
  void start(P& p, double s, double mean_t, const WindowBounds& win, const Calibration* warm) {
    resolve_kalman_auto(p, s, mean_t);
    const std::size_t n = a.pixels();
    reset_kalman_state(a.data(), b.data(), paa.data(), pab.data(), pbb.data(), n, *p.gain_sigma,
                       *p.bias_sigma);
    for (Frame<float>* f : {&yref, &tref}) std::fill(f->data(), f->data() + n, 0.0f);
    destriper->reset();
    updated_fraction = 0;
    consts = staged_consts(p);
    consts.win = &win;
    initialised = true;
    if (warm) apply_warm_start(*warm, a.data(), b.data(), paa.data(), pbb.data(), n);
  }
  /// The gate of this frame: frame 0 always updates (no reference yet); later frames use the
  /// (given or derived) gate, 0 disabling it.
  void set_gate(const std::optional<double>& gate, long long frame) noexcept {
    consts.gate = frame > 0 && gate.value_or(0.0) > 0 ? static_cast<float>(*gate) : 0.0f;
  }
  /// The planes of the kernel.
  StagedPlanes planes(int width, int height) noexcept {
    return {{a.data(), b.data(), paa.data(), pab.data(), pbb.data(), width, height},
            yref.data(),
            tref.data(),
            nullptr};
  }
  CorrectorState view() const { return {a.view(), b.view(), paa.view(), pab.view(), pbb.view()}; }
};

/// What kalman-dg and kalman-robust hold around their state: the first frames as float and the
/// scratch of their medians, the window and the banded runner.
struct StagedMethodBase {
  using State = StagedState;
  State state;
  Frame<float> y;    // frames 0 and 1 as float
  Frame<float> tmp;  // scratch for the medians of the first two frames
  std::vector<double> colsum;
  WindowBounds win;
  std::unique_ptr<StagedRunner> runner;

  /// Allocates everything for width×height (the runner as StagedRunner's constructor).
  void allocate(int width, int height, int radius, int border_radius, bool squares, int threads,
                bool column_sums);
  /// Frame 0's scale (frame0_scale over `in` on the clipped window of half-width r); leaves Y₀
  /// as float in `y`.
  Frame0Scale frame0(AnyConstView in, int r) noexcept;
  /// σ_t from frame 1 `in` and the references of frame 0 (temporal_sigma).
  double sigma_t(AnyConstView in) noexcept;
  /// Runs the kernel over the frame of step `s` with constants `c` and reports the filter means,
  /// the probe's post-update P with its pre-update gains `probe_k` (when the method has a probe)
  /// and the share of pixels updated, which the state keeps for the next frame's tests.
  template <class Step>
  StagedTotals run_frame(Step& s, const StagedConsts& c, ProbeGain probe_k) noexcept {
    const int w = s.width, h = s.height, px = s.params.probe_x, py = s.params.probe_y;
    const StagedTotals tot = runner->run(s.in, {}, s.out, state.planes(w, h), c);
    const double n = static_cast<double>(w) * h;
    set_kalman_means(s.diag, tot, n);
    if (px >= 0) set_probe(s.diag, state.paa(px, py), state.pbb(px, py), probe_k);
    state.updated_fraction = static_cast<double>(tot.updated) / n;
    s.diag.set("updated-fraction", state.updated_fraction);
    return tot;
  }
  CorrectorState view() const { return state.view(); }
  /// After a load: the kernel's window pointer is set with the constants on the first frame.
  template <class P>
  void loaded(P&) {
    state.level.check_loaded();
    if (state.initialised) state.consts.win = &win;
  }
};

}  // namespace irnuc::detail
