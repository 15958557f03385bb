// SPDX-License-Identifier: Apache-2.0
// Internal: calls a generic function with an AnyConstView viewed as its real sample type.
#pragma once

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

}  // namespace irnuc::detail
