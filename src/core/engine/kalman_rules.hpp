// SPDX-License-Identifier: Apache-2.0
// Internal: the rules the Kalman methods share, each written once: the frame-0 scale (MAD), the
// temporal noise σ_t, the probe pixel's gain, the band split and the diagnostics they report.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <iterator>

#include "irnuc/corrector.hpp"
#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// Robust scale of frame 0: s = 1.4826·MAD(Y − T), floored at 0.5 (a uniform frame carries no
/// scale: one quantisation step), and the mean of T, T the local mean over the clipped window of
/// half-width r (eq. 4).
struct Frame0Scale {
  double s, mean_t;
};
/// `y` holds Y₀ as a dense w×h float plane; `t` and `d` are dense w×h scratch planes (they may be
/// the same plane), `colsum` w doubles. O(W·H) average, no allocation.
Frame0Scale frame0_scale(const float* y, float* t, float* d, double* colsum, int w, int h,
                         int r) noexcept;

/// Temporal noise σ_t (DN) from the first frame pair: 1.4826·median|Δ(ΔY)|/2 over horizontal
/// neighbours of ΔY = Y₁ − Y₀ (the static nonuniformity cancels in ΔY, a global offset change
/// and smooth scene motion in its differences, and the median ignores the edges that moved),
/// non-finite differences left out, floored at 0.5 (below a quantisation step the data cannot
/// tell). Dense w×h planes; `d` is scratch. O(W·H) average, no allocation.
double temporal_sigma(const float* y1, const float* y0, int w, int h, float* d) noexcept;

/// The Kalman gains of eq. 6 at one pixel from its pre-update covariance, local mean t and
/// observation noise r: K = Φ P Hᵀ / f, f = H P Hᵀ + r, with f ≥ r guarding a covariance that
/// rounding made indefinite.
struct ProbeGain {
  double k_a, k_b;
};
inline ProbeGain probe_gain(double paa, double pab, double pbb, double t, double r, double alpha,
                            double beta) noexcept {
  const double u = paa * t + pab, v = pab * t + pbb, f = std::max(t * u + v + r, r);
  return {alpha * u / f, beta * v / f};
}

/// Sum and sum of squares of `in` over the window [xa, xb]×[ya, yb] (inclusive, inside the
/// frame), row by row: the probe's local statistics, O(window).
struct WindowSums {
  double sum = 0, sq = 0, count = 0;
};
WindowSums window_sums(AnyConstView in, int xa, int xb, int ya, int yb) noexcept;

/// Worker threads for a `threads` parameter (0: every hardware thread, at least 1).
int worker_threads(int threads) noexcept;
/// Row bands for `threads` workers over `height` rows with a window of half-width `radius`: a
/// few bands per thread let the dynamic hand-out absorb other load on the machine; bands
/// shorter than the window would spend more on their halo (2r rows of column sums) than on work.
int row_bands(int height, int threads, int radius) noexcept;

/// Adds one row's sums of the filter (p_a, p_b, k_a, k_b) to `t`.
template <class Sums, class Row>
void add_filter_sums(Sums& t, const Row& r) noexcept {
  t.p_a += r.p_a;
  t.p_b += r.p_b;
  t.k_a += r.k_a;
  t.k_b += r.k_b;
}

/// The diagnostics of the per-pixel Kalman filter (kalman): the frame means of the diagonal of
/// P and of the gain K (the paper's Figs 3, 6, 9), then the same at the probe pixel.
inline constexpr DiagnosticSpec kKalmanDiagnostics[] = {
    {"mean-p-gain", "gain^2", "mean over pixels of P_AA, the gain variance", "covariance",
     "Diagonal of the error covariance P_k (cf. the paper's Figs 3a, 6a, 9a)", "probe-p-gain"},
    {"mean-p-bias", "DN^2", "mean over pixels of P_BB, the bias variance", "covariance",
     "Diagonal of the error covariance P_k (cf. the paper's Figs 3a, 6a, 9a)", "probe-p-bias"},
    {"mean-k-gain", "1/DN", "mean over pixels of K_A, the gain update per DN of innovation",
     "kalman_gain", "Kalman gain K_k (cf. the paper's Figs 3b, 6b, 9b)", "probe-k-gain"},
    {"mean-k-bias", "1", "mean over pixels of K_B, the bias update per DN of innovation",
     "kalman_gain", "Kalman gain K_k (cf. the paper's Figs 3b, 6b, 9b)", "probe-k-bias"},
    {"probe-p-gain", "gain^2", "P_AA at the probe pixel, after the update", "", "", "", true},
    {"probe-p-bias", "DN^2", "P_BB at the probe pixel, after the update", "", "", "", true},
    {"probe-k-gain", "1/DN", "K_A at the probe pixel", "", "", "", true},
    {"probe-k-bias", "1", "K_B at the probe pixel", "", "", "", true},
};

/// kKalmanDiagnostics and then the share of pixels the update gate let learn (kalman-dg,
/// kalman-robust).
inline constexpr auto kGatedKalmanDiagnostics = [] {
  std::array<DiagnosticSpec, std::size(kKalmanDiagnostics) + 1> a{};
  std::copy(std::begin(kKalmanDiagnostics), std::end(kKalmanDiagnostics), a.begin());
  a.back() = {"updated-fraction", "1",
              "share of pixels the update gate let learn this frame, in [0, 1]"};
  return a;
}();

/// Sets the frame means of the filter (mean-p-gain, mean-p-bias, mean-k-gain, mean-k-bias) from
/// per-frame sums over `pixels` pixels.
template <class Sums>
void set_kalman_means(Diagnostics& d, const Sums& s, double pixels) noexcept {
  d.set("mean-p-gain", s.p_a / pixels);
  d.set("mean-p-bias", s.p_b / pixels);
  d.set("mean-k-gain", s.k_a / pixels);
  d.set("mean-k-bias", s.k_b / pixels);
}
/// Sets the probe pixel's values: its post-update P_AA, P_BB and the gains of the update.
inline void set_probe(Diagnostics& d, double p_gain, double p_bias, ProbeGain k) noexcept {
  d.set("probe-p-gain", p_gain);
  d.set("probe-p-bias", p_bias);
  d.set("probe-k-gain", k.k_a);
  d.set("probe-k-bias", k.k_b);
}

}  // namespace irnuc::detail
