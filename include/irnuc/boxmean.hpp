// SPDX-License-Identifier: Apache-2.0
// Local mean over a (2r+1)×(2r+1) window clipped to the image: the paper's eq. 4 input irradiance.
#pragma once

#include "irnuc/frame.hpp"

namespace irnuc {

/// out(x,y) = mean of in over the window [x−r, x+r]×[y−r, y+r] intersected with the image,
/// divided by the number of pixels inside it. radius r ≥ 0; `out` has `in`'s shape.
/// Exact integer sums for u8/u16 (radius ≤ 63; SIMD), double running sums for f32. Cost
/// O(width·height), independent of r; allocates O(width + r) scratch.
void box_mean(AnyConstView in, FrameView<float> out, int radius);

}  // namespace irnuc
