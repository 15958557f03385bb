// SPDX-License-Identifier: Apache-2.0
// Frame shape checks and pixel conversion between sample types and byte orders.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "io_internal.hpp"

namespace irnuc::io_detail {

bool shape_ok(std::int64_t w, std::int64_t h) {
  constexpr std::int64_t kMax = std::int64_t{1} << 20;
  return w > 0 && h > 0 && w <= kMax && h <= kMax && w * h < (std::int64_t{1} << 31);
}

void check_ceiling(std::int64_t w, std::int64_t h, std::int64_t max_pixels, const std::string& what,
                   const std::string& path, std::int64_t frame) {
  if (max_pixels < 1)
    throw InvalidArgument(
        "the frame-size ceiling (max_pixels) must be at least 1, got " + std::to_string(max_pixels),
        {path});
  if (w > 0 && h > 0 && w > max_pixels / h)
    throw DataError(what + " " + std::to_string(w) + "x" + std::to_string(h) + " = " +
                        std::to_string(w * h) + " pixels is above the frame-size ceiling of " +
                        std::to_string(max_pixels) +
                        " pixels (raise it with --max-pixels if the file is genuine)",
                    {path, frame});
}

void copy_samples(const void* src, void* dst, std::size_t n, std::size_t size, bool swap) {
  if (!swap || size == 1) {
    std::memcpy(dst, src, n * size);
    return;
  }
  const auto* s = static_cast<const unsigned char*>(src);
  auto* d = static_cast<unsigned char*>(dst);
  if (size == 2) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint16_t v;
      std::memcpy(&v, s + 2 * i, 2);
      v = __builtin_bswap16(v);
      std::memcpy(d + 2 * i, &v, 2);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, s + 4 * i, 4);
      v = __builtin_bswap32(v);
      std::memcpy(d + 4 * i, &v, 4);
    }
  }
}

namespace {

template <class S, class D>
D convert_sample(S s) {
  if constexpr (std::is_same_v<S, D>)
    return s;
  else if constexpr (std::is_same_v<D, float>)
    return static_cast<float>(s);
  else if constexpr (std::is_same_v<S, float>)
    return round_sample<D>(s);
  else if constexpr (sizeof(S) > sizeof(D))
    return static_cast<D>(std::min<S>(s, std::numeric_limits<D>::max()));
  else
    return static_cast<D>(s);
}

template <class S, class D>
void convert_rows(const AnyConstView& in, D* out) {
  const ConstView<S> v = in.as<S>();
  for (int y = 0; y < v.height; ++y) {
    const S* r = v.row(y);
    D* o = out + static_cast<std::size_t>(y) * v.width;
    if constexpr (std::is_same_v<S, D>) {
      std::memcpy(o, r, sizeof(S) * static_cast<std::size_t>(v.width));
    } else {
      for (int x = 0; x < v.width; ++x) o[x] = convert_sample<S, D>(r[x]);
    }
  }
}

template <class D>
void convert_to(const AnyConstView& in, D* out) {
  switch (in.type) {
    case PixelType::u8: convert_rows<std::uint8_t, D>(in, out); break;
    case PixelType::u16: convert_rows<std::uint16_t, D>(in, out); break;
    case PixelType::f32: convert_rows<float, D>(in, out); break;
  }
}

}  // namespace

void convert_frame(AnyConstView in, PixelType out_type, bool big_endian, void* dst) {
  switch (out_type) {
    case PixelType::u8: convert_to(in, static_cast<std::uint8_t*>(dst)); break;
    case PixelType::u16: convert_to(in, static_cast<std::uint16_t*>(dst)); break;
    case PixelType::f32: convert_to(in, static_cast<float*>(dst)); break;
  }
  const std::size_t size = pixel_size(out_type);
  if (size > 1 && big_endian == kLittleHost)
    copy_samples(dst, dst, static_cast<std::size_t>(in.width) * in.height, size, true);
}

}  // namespace irnuc::io_detail
