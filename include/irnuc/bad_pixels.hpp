// SPDX-License-Identifier: Apache-2.0
// Static bad-pixel maps: dead, hot and blinking pixels found from a flat field or from a
// sequence's temporal statistics (docs/methods.md, "Bad pixels").
#pragma once

#include <cstdint>
#include <vector>

#include "irnuc/frame.hpp"

namespace irnuc {

/// What a pixel of a bad-pixel map is. Maps store these codes; any nonzero value is bad.
enum class BadPixelKind : std::uint8_t { good = 0, dead = 1, hot = 2, blinking = 3 };

/// Thresholds of the detector. Robust z-scores are (v − median of v over the window around the
/// pixel) / (1.4826 · MAD over the frame of that difference): a pixel far from its neighbours
/// compared with how far pixels usually are.
struct BadPixelOptions {
  /// The input is a flat field (uniform scene: the temporal mean is the pixel's response)
  /// instead of a scene sequence (blinking is then judged on the residual to the 8-neighbour
  /// mean, which removes the scene).
  bool flat = false;
  double hot_z = 8.0;   ///< hot: z of the temporal mean above this (> 0)
  double dead_z = 8.0;  ///< dead: z of the temporal mean below −this (> 0)
  /// dead (stuck): temporal std below this fraction of the window's median std, where that
  /// median is at least min_std; 0 disables. In [0, 1).
  double stuck_fraction = 0.1;
  double min_std = 0.5;  ///< DN: the least median std at which stuck pixels are judged (≥ 0)
  /// blinking: z of the RMS frame-to-frame jump of the sample (flat) or of its residual to the
  /// 8-neighbour mean (sequence) above this
  double blink_z = 12.0;
  int window = 5;  ///< side of the median window, odd, 3..31 pixels
  /// Sequences only: a pixel is flagged by a z-score only when its |z| is the largest of its
  /// 3×3 and exceeds this times the second largest |z| of its 8 neighbours, so scene edges
  /// (lines, blobs) are not defects, nor the neighbours of one; adjacent defects are then found
  /// one at a time. 0 disables (flat fields never apply it: lines of dead pixels are found
  /// there). ≥ 0.
  double isolation = 3.0;
};

/// Accumulates per-pixel temporal statistics of a sequence, frame by frame (3 double and 4 float
/// planes, allocated in the constructor; add() allocates nothing), and classifies the pixels.
class BadPixelDetector {
 public:
  /// Throws InvalidArgument for an empty shape.
  BadPixelDetector(int width, int height, bool flat);
  /// Adds one frame (u8, u16 or f32; non-finite samples count as dead). Throws InvalidArgument
  /// on a shape mismatch. O(W·H).
  void add(AnyConstView frame);
  long long frames() const noexcept { return n_; }
  /// The map (BadPixelKind codes). Blinking needs ≥ 2 frames, stuck needs ≥ 2 frames; with one
  /// frame only dead and hot are judged. Throws InvalidArgument for bad options or no frames.
  /// O(W·H·window²).
  Frame<std::uint8_t> detect(const BadPixelOptions& opt) const;

 private:
  int w_, h_;
  bool flat_;
  long long n_ = 0;
  std::vector<double> sum_, sq_, jump_;  // Σy, Σy², Σ(Δr)² per pixel
  std::vector<std::uint8_t> nonfinite_;
  std::vector<float> row_, res_, prev_;  // the frame as float, its residual r, the previous r
};

}  // namespace irnuc
