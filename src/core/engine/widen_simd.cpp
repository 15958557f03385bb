// SPDX-License-Identifier: Apache-2.0
// Highway kernels widening integer rows to float with their range, for every x86 target, picked
// at run time.
#include "engine/widen_simd.hpp"

#include <cstddef>
#include <cstdint>

#include "framework/pixel_dispatch.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/widen_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class T>
void WidenRows(const T* HWY_RESTRICT src, std::ptrdiff_t stride, float* HWY_RESTRICT dst, int w,
               int y0, int y1, float& lo, float& hi) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const hn::Rebind<T, decltype(df)> dt;
  const int N = static_cast<int>(hn::Lanes(df));
  auto vlo = hn::Set(df, lo), vhi = hn::Set(df, hi);
  float l = lo, u = hi;
  for (int y = y0; y < y1; ++y) {
    const T* r = src + y * stride;
    float* d = dst + static_cast<std::size_t>(y) * w;
    int x = 0;
    for (; x + N <= w; x += N) {
      const auto v = hn::ConvertTo(df, hn::PromoteTo(di, hn::LoadU(dt, r + x)));
      hn::StoreU(v, df, d + x);
      vlo = hn::Min(vlo, v);
      vhi = hn::Max(vhi, v);
    }
    for (; x < w; ++x) {
      const float s = static_cast<float>(r[x]);
      d[x] = s;
      l = s < l ? s : l;
      u = s > u ? s : u;
    }
  }
  const float vl = hn::GetLane(hn::MinOfLanes(df, vlo)), vu = hn::GetLane(hn::MaxOfLanes(df, vhi));
  lo = vl < l ? vl : l;
  hi = vu > u ? vu : u;
}

void WidenU16(const std::uint16_t* src, std::ptrdiff_t stride, float* dst, int w, int y0, int y1,
              float& lo, float& hi) {
  WidenRows(src, stride, dst, w, y0, y1, lo, hi);
}

void WidenU8(const std::uint8_t* src, std::ptrdiff_t stride, float* dst, int w, int y0, int y1,
             float& lo, float& hi) {
  WidenRows(src, stride, dst, w, y0, y1, lo, hi);
}

}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace irnuc::detail {

HWY_EXPORT(WidenU16);
HWY_EXPORT(WidenU8);

void widen_rows_with_range(const AnyConstView& in, float* dst, int y0, int y1, float& lo,
                           float& hi) noexcept {
  switch (in.type) {
    case PixelType::u16:
      HWY_DYNAMIC_DISPATCH(WidenU16)
      (static_cast<const std::uint16_t*>(in.data), in.stride, dst, in.width, y0, y1, lo, hi);
      return;
    case PixelType::u8:
      HWY_DYNAMIC_DISPATCH(WidenU8)
      (static_cast<const std::uint8_t*>(in.data), in.stride, dst, in.width, y0, y1, lo, hi);
      return;
    case PixelType::f32: break;
  }
  copy_rows_with_range(in, dst, y0, y1, lo, hi);
}

}  // namespace irnuc::detail
#endif  // HWY_ONCE
