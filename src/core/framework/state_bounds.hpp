// SPDX-License-Identifier: Apache-2.0
// Internal: the physical scales the methods' state bounds are built from (StateVisitor, Bounds).
// They are wide enough for any real state: levels (offsets, means, references) within 2^20
// times the widest integer input range, variances bounded so that the filters' products stay
// within float32.
#pragma once

#include <limits>

#include "irnuc/state.hpp"

namespace irnuc::detail::state_bounds {

inline constexpr double kInputRange = 65536;               // DN: the 16-bit input range
inline constexpr double kLevel = 1048576.0 * kInputRange;  // 2^36 DN
inline constexpr double kLevelVar = kLevel * kLevel;       // 2^72 DN^2
inline constexpr double kGainVar = 1e6;                    // a gain's variance (unitless)
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A level in DN (offset, mean, reference): [-2^36, 2^36].
inline constexpr Bounds kLevelBounds{-kLevel, kLevel};
/// A level's variance in DN^2: [0, 2^72].
inline constexpr Bounds kLevelVarBounds{0, kLevelVar};
/// A gain's variance: [0, 10^6].
inline constexpr Bounds kGainVarBounds{0, kGainVar};
/// A non-negative spread in DN (a deviation): [0, 2^36].
inline constexpr Bounds kSpreadBounds{0, kLevel};
/// A share: [0, 1].
inline constexpr Bounds kShareBounds{0, 1};

}  // namespace irnuc::detail::state_bounds
