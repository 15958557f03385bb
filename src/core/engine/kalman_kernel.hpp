// SPDX-License-Identifier: Apache-2.0
// Internal: the fused per-row-band kernel of the `kalman` method (local mean + eqs 5–7 + output).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// Structure-of-arrays float32 filter state, each plane width×height contiguous.
struct KalmanPlanes {
  float* a;    ///< gain estimate
  float* b;    ///< bias estimate
  float* paa;  ///< covariance P_AA
  float* pab;  ///< covariance P_AB
  float* pbb;  ///< covariance P_BB
  int width, height;
};

/// Constants of one run of the filter.
struct KalmanConsts {
  float alpha, beta;  ///< Φ diagonal
  float r;            ///< observation noise variance R
  float q_a, q_b;     ///< process noise Q diagonal
  int radius;         ///< local-mean half window r
};

/// Sums over one output row, for the per-frame diagnostics. Kept per row (not per band) so the
/// frame total, reduced over rows in order, does not depend on how rows were split into bands.
struct KalmanRowSums {
  double p_a = 0, p_b = 0, k_a = 0, k_b = 0;
};

/// Window of the local mean per row and per column: the inclusive range [lo, hi] of rows
/// (columns) averaged for row y (column x). Half-width h(i) = min(r, max(min(i, n−1−i), keep)),
/// lo = max(0, i−h), hi = min(n−1, i+h): keep ≥ r is the paper's clipped window, smaller keep
/// shrinks it symmetrically towards the border (kalman-dg). Both bounds are monotone
/// non-decreasing in i, so the running column sums add the rows entering and subtract the rows
/// leaving.
struct WindowBounds {
  std::vector<int> xlo, xhi, ylo, yhi;
  std::vector<float> inv_sqrt_w, inv_sqrt_h;  ///< 1/√(window width), 1/√(window height)
  std::vector<double> cols;                   ///< window width per column
  int radius = 0;
  WindowBounds() = default;
  WindowBounds(int width, int height, int radius, int keep);
};

/// Scratch of one worker, allocated once for a frame width and radius: column sums, their
/// padded prefix sums, one row of local means and the clipped column counts (and, with
/// `squares`, the same for the squared samples and one row of R, for the edge-aware stage).
class KalmanWorkspace {
 public:
  KalmanWorkspace(int width, int radius, bool squares = false);
  KalmanWorkspace(KalmanWorkspace&&) noexcept = default;
  KalmanWorkspace& operator=(KalmanWorkspace&&) noexcept = default;

  int width() const noexcept { return width_; }
  int radius() const noexcept { return radius_; }
  /// Column sums of the current window, u8/u16 input (exact: radius ≤ 63 keeps them < 2³¹).
  std::int32_t* colsum_i() const noexcept { return colsum_i_; }
  /// Column sums of the current window, f32 input.
  double* colsum_d() const noexcept { return colsum_d_; }
  /// prefix[j] = Σ colsum[0 .. j−r−1], 0 left of the image and the row total right of it
  /// (length width + 2r + 1 + slack), so a clipped window sum is one difference. The integer
  /// version wraps mod 2³²: differences of windows (< 2³¹) stay exact.
  std::uint32_t* prefix_i() const noexcept { return prefix_i_; }
  double* prefix_d() const noexcept { return prefix_d_; }
  /// Local mean of the current row (scalar reference path).
  float* t_row() const noexcept { return t_row_; }
  /// Pixels of the clipped window per column, min(w−1, x+r) − max(0, x−r) + 1 (1 in the slack).
  const double* cols() const noexcept { return cols_; }
  const float* cols_f() const noexcept { return cols_f_; }
  /// Column sums and padded prefix of the squared samples (double; null without `squares`).
  double* colsum_sq() const noexcept { return colsum_sq_; }
  double* prefix_sq() const noexcept { return prefix_sq_; }
  /// One row of the observation noise R (staged kernel).
  float* r_row() const noexcept { return r_row_; }
  /// Column sums of the output over the rows of the last band (staged kernel, column_sums).
  double* col_out() const noexcept { return col_out_; }

 private:
  struct Free {
    void operator()(void* p) const noexcept;
  };
  std::unique_ptr<void, Free> mem_;
  int width_ = 0, radius_ = 0;
  std::int32_t* colsum_i_ = nullptr;
  double* colsum_d_ = nullptr;
  std::uint32_t* prefix_i_ = nullptr;
  double* prefix_d_ = nullptr;
  float* t_row_ = nullptr;
  double* cols_ = nullptr;
  float* cols_f_ = nullptr;
  double* colsum_sq_ = nullptr;
  double* prefix_sq_ = nullptr;
  float* r_row_ = nullptr;
  double* col_out_ = nullptr;
};

/// Runs the filter for rows [y0, y1) (y0 == y1 allowed): computes T with running sums over the
/// clipped window, updates the state with eqs 5–7, writes out = (Y − B̂)/max(Â, kMinGain) and
/// row_sums[y] for every y written. The window's starting column sums are recomputed from the
/// rows around y0, so bands are independent. SIMD with runtime dispatch; noexcept, no allocation.
void kalman_band(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                 const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                 KalmanRowSums* row_sums) noexcept;

/// The scalar reference of kalman_band: the same formulas one pixel at a time (the window-sum
/// engine at one lane). For u8/u16 input kalman_band reproduces it bit for bit (output and
/// state); for f32 input the double prefix sums are grouped by lanes there and sequential here
/// (differences of the order of 1e-16 relative before rounding T).
/// Row sums agree to float rounding (the SIMD path sums in lanes).
void kalman_band_scalar(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                        const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                        KalmanRowSums* row_sums) noexcept;

/// The kernel's local mean alone (T of eq. 4 for rows [y0, y1)), with the same SIMD running
/// sums as kalman_band: for benchmarks and tests. Equals irnuc::box_mean for u8/u16.
void kalman_local_mean(AnyConstView in, FrameView<float> out, int radius, int y0, int y1,
                       KalmanWorkspace& ws) noexcept;

/// Scalar reference of kalman_local_mean (the window sums of kalman_band_scalar).
void kalman_local_mean_scalar(AnyConstView in, FrameView<float> out, int radius, int y0, int y1,
                              KalmanWorkspace& ws) noexcept;

/// Constants of the staged kernel (kalman-dg, kalman-robust): the paper's update plus stages.
struct StagedConsts {
  float alpha, beta;         ///< Φ diagonal
  float r;                   ///< base observation noise variance R
  float q_a, q_b;            ///< process noise Q diagonal
  bool revert = true;        ///< gain reverts to 1: A ← αA + (1 − α) + K_A e
  float gate = 0;            ///< update gate g; ≤ 0: every pixel updates
  bool gate_on_mean = true;  ///< the gate watches T (threshold g/√(window pixels)) or Y (g)
  bool predict = false;      ///< gated pixels run the prediction (else frozen)
  float edge = 0;            ///< edge-aware R: R + edge·max(0, var_w(Y) − s2); 0 = off
  /// Structure term of the gate (needs edge > 0): the threshold grows by
  /// gate_structure·√max(0, var_w(Y) − s2), the scene's own spread in the window, so T must
  /// move by a fixed fraction of the local contrast (about gate_structure·r pixels of scene
  /// motion at an edge) since the last update. 0 = off.
  float gate_structure = 0;
  /// Flat windows of a moving frame (needs edge > 0): when `flat_open`, a pixel whose window
  /// holds no scene structure beyond the pattern (R_eff ≤ flat_r) updates even if its own T
  /// did not move: there T is an unbiased irradiance estimate. Not counted as a gate opening.
  bool flat_open = false;
  float flat_r = 0;
  float s2 = 0;
  float clamp = 0;  ///< innovation limit c (DN): |e| ≤ c; ≤ 0 = none
  float out_lo = -HUGE_VALF, out_hi = HUGE_VALF;  ///< output bound
  /// Sum the output of the band per column into the workspace's col_out() (destriping).
  bool column_sums = false;
  const WindowBounds* win = nullptr;
};

/// Planes of the staged kernel: the state, the gate's references (Y and T at each pixel's last
/// update) and an optional external irradiance estimate T (null: the local mean of `in`).
struct StagedPlanes {
  KalmanPlanes k;
  float* yref;
  float* tref;
  const float* t_ext = nullptr;
};

/// Per-row sums of the staged kernel (diagnostics and the count of pixels whose gate opened).
struct StagedRowSums {
  double p_a = 0, p_b = 0, k_a = 0, k_b = 0;
  long updated = 0;
  float y_lo = HUGE_VALF, y_hi = -HUGE_VALF;  ///< range of the row's observations Y
  double out_sum = 0;  ///< sum of the row's output (for the destriping stage's row means)
};

/// The staged kernel for rows [y0, y1): T from running sums over `c.win` (or `s.t_ext`), R
/// (edge-aware), the gate, the guarded update (kernel::StagedStep), the bounded output. `in`
/// provides the window sums and Y; when `obs.data` is set (same shape) Y is read from it and
/// non-finite samples there neither update nor reach the output (their `in` value is used).
/// SIMD with runtime dispatch; noexcept, no allocation. The workspace needs `squares` when
/// c.edge > 0.
void staged_band(AnyConstView in, ConstView<float> obs, FrameView<float> out, const StagedPlanes& s,
                 const StagedConsts& c, int y0, int y1, KalmanWorkspace& ws,
                 StagedRowSums* row_sums) noexcept;
/// Scalar reference of staged_band (bit for bit the same output and state for u8/u16).
void staged_band_scalar(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                        const StagedPlanes& s, const StagedConsts& c, int y0, int y1,
                        KalmanWorkspace& ws, StagedRowSums* row_sums) noexcept;

/// Name of the SIMD target the dispatcher picks on this machine ("AVX3", "AVX2", "SSE4", …).
std::string kalman_simd_target();
/// Names of every compiled target this CPU can run, best first.
std::vector<std::string> kalman_simd_targets();
/// Test hook: restricts dispatch to the named target (one of kalman_simd_targets()); an empty
/// name restores the normal choice. Global; not thread-safe against concurrent kernels.
bool kalman_force_simd_target(const std::string& name);

/// Smallest |Â| used when dividing: keeps dead pixels (Â → 0) finite.
inline constexpr float kMinGain = 1e-3f;

}  // namespace irnuc::detail
