// SPDX-License-Identifier: Apache-2.0
// Internal: global scale about the frame centre plus translation between two frames
// (coarse-to-fine Gauss-Newton on block-mean pyramids), the registration a zoom needs.
#pragma once

#include "engine/mr_register.hpp"
#include "framework/thread_pool.hpp"

namespace irnuc::detail {

/// cur(x, y) ≈ prev(c_x + a·(x − c_x) + b_x, c_y + a·(y − c_y) + b_y), with (c_x, c_y) the
/// centre of the level-0 frame ((w − 1)/2, (h − 1)/2) and (b_x, b_y) in level-0 pixels. With
/// a = 1 this is the Shift of register_translation: b = (dx, dy).
struct Similarity {
  double a = 1, bx = 0, by = 0;
  /// Robust residual std after alignment (the frames' units) and the share of the compared
  /// pixels used (inliers), both at the finest level.
  double residual = 0, inliers = 0;
  bool valid = false;
};

/// Registers `cur` to `prev` (pyramids of the same shape and depth) from `guess`: Gauss-Newton
/// iterations (bilinear warp of prev, the gradient taken from cur, residuals beyond 3 robust
/// std left out after the first iteration) from level `coarsest` (clamped to the pyramid) down
/// to `finest`, at most `iters` per level, stopping when a step moves the frame's corners by
/// less than 1e-3 level pixels. With `scale` false, a stays guess.a and only b is fitted.
/// Pixels within `margin` level-0 pixels of the border, and those whose match falls outside
/// the frame, are left out. The guess must be within the basin of the coarsest level (about
/// 2^coarsest level-0 pixels and a scale error that moves a corner as far). Invalid when a
/// level has fewer than 16 usable pixels or no texture. Cost: O(pixels of the levels used) per
/// iteration; allocates nothing. With `pool` (not running a job) the rows of a large level are
/// summed on it; the result is the same with and without one, on any number of threads.
Similarity register_similarity(const Pyramid& prev, const Pyramid& cur, const Similarity& guess,
                               int coarsest, int finest, int margin, int iters = 8,
                               bool scale = true, ThreadPool* pool = nullptr);

}  // namespace irnuc::detail
