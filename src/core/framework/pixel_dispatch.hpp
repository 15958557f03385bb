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

/// Copies rows [y0, y1) of `in` as float into `dst` (row y at dst + y·in.width) and widens
/// [lo, hi] to their samples. The samples must be finite (the input guard replaced the others).
/// O(pixels of the rows).
inline void copy_rows_with_range(const AnyConstView& in, float* dst, int y0, int y1, float& lo,
                                 float& hi) noexcept {
  with_input(in, [&](auto v) {
    // The range in eight lanes of locals: through the references every store to dst might
    // change it (a store-to-load chain that was a quarter of `structured`'s time), and one
    // running min is a reduction the compiler does not vectorise without -ffinite-math-only.
    // The ternary form is what minps/maxps compute; on finite values the lanes' min and max
    // are the same range as std::min/std::max in any order.
    float l[8], u[8];
    for (int j = 0; j < 8; ++j) {
      l[j] = lo;
      u[j] = hi;
    }
    const int w = in.width;
    for (int y = y0; y < y1; ++y) {
      const auto* r = v.row(y);
      float* d = dst + static_cast<std::size_t>(y) * w;
      int x = 0;
      for (; x + 8 <= w; x += 8)
        for (int j = 0; j < 8; ++j) {
          const float s = static_cast<float>(r[x + j]);
          d[x + j] = s;
          l[j] = s < l[j] ? s : l[j];
          u[j] = s > u[j] ? s : u[j];
        }
      for (; x < w; ++x) {
        const float s = static_cast<float>(r[x]);
        d[x] = s;
        l[0] = s < l[0] ? s : l[0];
        u[0] = s > u[0] ? s : u[0];
      }
    }
    for (int j = 0; j < 8; ++j) {
      lo = l[j] < lo ? l[j] : lo;
      hi = u[j] > hi ? u[j] : hi;
    }
  });
}

/// copy_rows_with_range over the whole frame. O(pixels).
inline void copy_with_range(const AnyConstView& in, float* dst, float& lo, float& hi) noexcept {
  copy_rows_with_range(in, dst, 0, in.height, lo, hi);
}

}  // namespace irnuc::detail
