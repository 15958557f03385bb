// SPDX-License-Identifier: Apache-2.0
// Internal: the registered-pair observation of `kalman-mr`: two detectors that saw the same
// scene point must give the same corrected value; a Kalman step on both.
#pragma once

#include <cstddef>

namespace irnuc::detail {

/// Per-pixel state of the corrected value x = c + g·(y − c) + o: gain g on the input centred at
/// the constant c, offset o (DN), and the 2×2 covariance [pgg pgo; pgo poo] of (g, o). Planes
/// of w·h floats, row-major, owned by the caller.
struct PairState {
  float *g, *o, *pgg, *pgo, *poo;
  double c;
};

/// x[i] = c + g[i]·(y[i] − c) + o[i] for n pixels.
void pair_correct(const float* y, const PairState& s, float* x, std::size_t n) noexcept;

struct PairParams {
  double r0;  ///< DN²: one frame's readout noise variance (the pair's is r0·(1 + Σ w_j²))
  double edge_weight;       ///< px²: interpolation and registration error per unit gradient²
  double outlier;           ///< residual test: |e| > outlier·sqrt(F) leaves the pair out
  double q_gain, q_offset;  ///< process noise added to pgg and poo on every learning frame
  int margin;               ///< pixels within this distance of the border are left out
};

struct PairStats {
  long long used = 0, outliers = 0;
  double mean_sq = 0;  ///< mean e² over the used pairs, DN²
};

/// One learning frame: pixel i of the current frame and the scene point at i + (dx, dy) in the
/// previous frame (bilinear over its four detectors j, weights w_j) give the residual
/// e = x_cur(i) − Σ w_j x_prev(j), with x from the state before this frame. Its variance is
/// F = H_i P_i H_iᵀ + Σ w_j² H_j P_j H_jᵀ + r0·(1 + Σ w_j²) + edge_weight·|∇x_cur(i)|², H = [y − c,
/// 1]. Pairs with e² > outlier²·F (moving objects, occlusions, bad registration) and those near the
/// border are left out. Each kept pair updates BOTH sides, as the Kalman step of the pair with the
/// other detectors' covariance treated as independent: detector i by −P_i H_iᵀ e/F and each j by
/// +w_j P_j H_jᵀ e/F, with the matching covariance decrements. The offsets' sum is preserved when
/// the covariances are equal, so the mean level cannot drift. `nu` and `ivf` are w·h scratch
/// planes. O(w·h), two passes.
PairStats pair_update(const float* y_prev, const float* y_cur, const float* x_prev,
                      const float* x_cur, PairState& s, int w, int h, double dx, double dy,
                      const PairParams& p, float* nu, float* ivf) noexcept;

}  // namespace irnuc::detail
