// SPDX-License-Identifier: Apache-2.0
// `kalman-mr`: the fixed pattern learnt from motion only. Each frame is registered to the
// previous one (global sub-pixel translation on the corrected frames); two detectors that saw
// the same scene point must give the same corrected value, and a Kalman step on that pair
// updates both (Hardie et al., Appl. Opt. 39(8), 2000; Zuo et al. 2011, IRLMS). A still scene
// and frame 0 teach nothing. Equations and measurements: docs/methods.md, "kalman-mr".
#pragma once

#include <optional>
#include <string>

#include "irnuc/params.hpp"

namespace irnuc {

/// Parameters of `kalman-mr`. Optionals left unset are derived from the first frames.
struct KalmanMrParams {
  /// Prior std of the gain g of x = c + g·(y − c) + o (unitless). Auto: s/|c|, clamped to
  /// [0.001, 1], with s the robust std of frame 0 around its 4-neighbour mean and c its mean.
  std::optional<double> gain_sigma;
  /// Prior std of the offset o, DN. Auto: s.
  std::optional<double> bias_sigma;
  /// One frame's readout noise variance, DN². Auto: from frames 0 and 1 (the robust std of
  /// the horizontal differences of Y1 − Y0, over 2, floored at 0.5 DN).
  std::optional<double> noise_var;
  /// Gauss-Markov memory: process noise (1 − beta²)·sigma² is added on every learning frame,
  /// so the filter keeps learning (and follows drift). (0.9, 1].
  double beta = 0.999;
  /// px²: R grows by this times the squared gradient of the corrected frame at the pixel
  /// (bilinear interpolation and registration error are proportional to it). ≥ 0.
  double edge_weight = 20;
  /// Residual test: a pair whose |e| exceeds this many std of its predicted spread is left
  /// out (moving objects, occlusions). > 0.
  double outlier = 3;
  /// The motion gate, pixels: frames whose registered shift is smaller learn nothing (a
  /// still camera; at zero shift both sides of the pair are the same detector). ≥ 0.
  double min_shift = 0.05;
  /// The registration's confidence, pixels: frames whose shift standard error is larger
  /// learn nothing (no texture, non-translational motion). > 0.
  double max_shift_error = 0.05;
  /// Long baselines: besides the previous frame, each moving frame is paired with a key
  /// frame (registered directly, the accumulated shift as the guess) until the camera has
  /// moved this many pixels from it or key_frames frames passed; then the frame becomes the
  /// key. Pairs a few tens of pixels apart reveal wide shading that neighbouring pairs only
  /// diffuse slowly. 0 disables. [0, 1024].
  double key_shift = 48;
  /// Largest age of the key frame, frames. [2, 10^6].
  int key_frames = 120;
  /// Pixels within this distance of the border are left out of the pairs. [1, 64].
  int margin = 2;
  /// Finest pyramid level of the registration (0 = full resolution, 1 = half): the
  /// uncorrected pixel pattern biases the full-resolution estimate toward zero shift. [0, 5].
  int register_level = 2;

  static const ParamTable<KalmanMrParams>& table();
};

/// The diagnostics kalman-mr reports for the last frame (Corrector::diagnostics(), by name):
/// "shift-dx", "shift-dy" (pixels, cur(x) ≈ prev(x + d), the camera's motion), "shift-error"
/// (its standard error, pixels; inf when not registered), "learnt" (1 when the frame passed the
/// motion gate and the confidence test), "used-fraction" (share of the pixels whose pair was
/// kept), "key-dx", "key-dy" (shift from the key frame) and "key-learnt".
/// Memory: about 14 float planes plus two pyramids. process() is O(W·H): the registration
/// (about 6 passes over a half-resolution pyramid), the pair update (two passes), the output
/// (one).

}  // namespace irnuc
