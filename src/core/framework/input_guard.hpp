// SPDX-License-Identifier: Apache-2.0
// Internal: the largest float32 sample magnitude the methods accept (see input_guard.cpp).
#pragma once

#include <string>

#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// Finite float32 samples must lie within ±kMaxInputMagnitude (2^32 DN): the methods square
/// samples, variances and window sums, which for larger values leave float32 range.
inline constexpr float kMaxInputMagnitude = 4294967296.0f;

/// A frame whose largest finite |x| is nonzero but below this (2^-40) is refused too: the
/// methods' variances of such values underflow float32 to 0 (0/0 in the LMS rate).
inline constexpr float kMinInputPeak = 9.094947e-13f;

/// Throws DataError naming `method`, `frame` and the first sample beyond kMaxInputMagnitude,
/// or the peak when it is below kMinInputPeak (all zeros is fine). NaN and ±Inf are left to the
/// bad-pixel stage. O(W·H), one vectorised pass (two when a sample is too large).
void check_input_magnitude(ConstView<float> in, const std::string& method, long long frame);

}  // namespace irnuc::detail
