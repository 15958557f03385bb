// SPDX-License-Identifier: Apache-2.0
// Internal: global sub-pixel translation between two frames (coarse-to-fine Lucas-Kanade on a
// block-mean pyramid) with its standard error, for the registration-based `kalman-mr`.
#pragma once

#include <vector>

namespace irnuc::detail {

/// Block-mean pyramid of a w×h float plane: level 0 is the plane, level l+1 the 2×2 means of
/// level l (odd last rows/columns dropped). O(w·h) to build, about 1/3 of the pixels extra.
class Pyramid {
 public:
  /// Without keep_full, level 0 is left empty (data(0) must then not be used): level 1 is
  /// built from `img` itself, which saves a copy of the plane.
  void build(const float* img, int w, int h, int levels, bool keep_full = true);
  int levels() const noexcept { return static_cast<int>(lv_.size()); }
  const float* data(int l) const noexcept { return lv_[static_cast<std::size_t>(l)].data(); }
  std::vector<float>& plane(int l) noexcept { return lv_[static_cast<std::size_t>(l)]; }
  int width(int l) const noexcept { return w_[static_cast<std::size_t>(l)]; }
  int height(int l) const noexcept { return h_[static_cast<std::size_t>(l)]; }

 private:
  std::vector<std::vector<float>> lv_;
  std::vector<int> w_, h_;
};

/// Levels for a w×h frame: halve while the smaller side stays ≥ 40 pixels (at most 6).
int pyramid_levels(int w, int h) noexcept;

/// A global translation: cur(x) ≈ prev(x + (dx, dy)), pixels of level 0.
struct Shift {
  double dx = 0, dy = 0;
  /// Standard error of the shift, pixels: residual std / sqrt(smallest eigenvalue of the
  /// gradient matrix), both at the finest level used; infinite when the frame has no texture.
  double se = 0;
  /// Robust residual std after alignment (DN) and the share of pixels used (inliers).
  double residual = 0, inliers = 0;
  bool valid = false;
};

/// Registers `cur` to `prev` (pyramids of the same shape and depth): an integer search of ±3
/// pixels around the guess at the coarsest level, then Gauss-Newton iterations (inverse
/// compositional, bilinear warp, residuals beyond 3 robust std left out) from the coarsest
/// level down to `finest` (0 = full resolution). Cost: O(pixels of the levels used) per
/// iteration, at most 4 iterations per level. Pixels within `margin` of the border (and those
/// whose match falls outside the frame) are left out.
Shift register_translation(const Pyramid& prev, const Pyramid& cur, double guess_dx,
                           double guess_dy, int finest, int margin);

/// How far the frame is from one translation at the shift (dx, dy) (level-0 pixels): one
/// Gauss-Newton step of the registration solved on each quadrant of level `level` alone, and
/// the largest distance between a quadrant's step and their mean. A translation gives about
/// the registration's own error in every quadrant; a zoom or rotation gives steps of opposite
/// sign in opposite quadrants. Infinite when a quadrant has no texture. Cost: O(pixels of the
/// level).
double translation_spread(const Pyramid& prev, const Pyramid& cur, double dx, double dy, int level,
                          int margin);

}  // namespace irnuc::detail
