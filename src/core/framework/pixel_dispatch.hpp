// SPDX-License-Identifier: Apache-2.0
// Internal: calls a generic function with an AnyConstView viewed as its real sample type.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// Calls fn(ConstView<T>) with the input viewed as its real sample type; returns fn's result.
template <class Fn>
decltype(auto) with_input(const AnyConstView& in, Fn&& fn) {
  switch (in.type) {
    case PixelType::u8: return std::forward<Fn>(fn)(in.as<std::uint8_t>());
    case PixelType::u16: return std::forward<Fn>(fn)(in.as<std::uint16_t>());
    case PixelType::f32: break;
  }
  return std::forward<Fn>(fn)(in.as<float>());
}

/// Copies `in` as float into `dst` (in.width×in.height, row-major) and widens [lo, hi] to its
/// samples. The samples must be finite (the input guard replaced the others): the ternary form
/// is minps/maxps, which the compiler vectorises (std::min's NaN order keeps it scalar), and
/// gives the same range as std::min/std::max on finite values. O(pixels).
inline void copy_with_range(const AnyConstView& in, float* dst, float& lo, float& hi) noexcept {
  with_input(in, [&](auto v) {
    for (int y = 0; y < in.height; ++y) {
      const auto* r = v.row(y);
      float* d = dst + static_cast<std::size_t>(y) * in.width;
      for (int x = 0; x < in.width; ++x) {
        const float s = static_cast<float>(r[x]);
        d[x] = s;
        lo = s < lo ? s : lo;
        hi = s > hi ? s : hi;
      }
    }
  });
}

}  // namespace irnuc::detail
