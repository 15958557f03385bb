// SPDX-License-Identifier: Apache-2.0
// Internal: an integer frame's rows widened to float with their range, in Highway SIMD.
#pragma once

#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// copy_rows_with_range (pixel_dispatch): rows [y0, y1) of `in` as float into `dst` (row y at
/// dst + y·in.width), [lo, hi] widened to their samples. u8 and u16 in SIMD: the same floats,
/// and the same range (integers have no NaN and no signed zero, so min and max in any order
/// agree); f32 through copy_rows_with_range itself. O(pixels of the rows).
void widen_rows_with_range(const AnyConstView& in, float* dst, int y0, int y1, float& lo,
                           float& hi) noexcept;

}  // namespace irnuc::detail
