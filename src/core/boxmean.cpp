// SPDX-License-Identifier: Apache-2.0
// Clipped-window local mean by running sums (eq. 4).
#include "irnuc/boxmean.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "irnuc/error.hpp"

namespace irnuc {
namespace {

template <class In, class Acc>
void box_mean_t(ConstView<In> in, FrameView<float> out, int r) {
  const int w = in.width, h = in.height;
  std::vector<Acc> col(static_cast<std::size_t>(w), Acc{0});
  for (int yy = 0; yy <= std::min(h - 1, r); ++yy)
    for (int x = 0; x < w; ++x) col[x] += static_cast<Acc>(in(x, yy));
  for (int y = 0; y < h; ++y) {
    if (y > 0) {
      if (y + r < h)
        for (int x = 0; x < w; ++x) col[x] += static_cast<Acc>(in(x, y + r));
      if (y - r - 1 >= 0)
        for (int x = 0; x < w; ++x) col[x] -= static_cast<Acc>(in(x, y - r - 1));
    }
    const int rows = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
    Acc run{0};
    for (int x = 0; x <= std::min(w - 1, r); ++x) run += col[x];
    float* o = out.row(y);
    for (int x = 0; x < w; ++x) {
      const int cols = std::min(w - 1, x + r) - std::max(0, x - r) + 1;
      o[x] = static_cast<float>(static_cast<double>(run) / (rows * cols));
      if (x + r + 1 < w) run += col[x + r + 1];
      if (x - r >= 0) run -= col[x - r];
    }
  }
}

}  // namespace

void box_mean(AnyConstView in, FrameView<float> out, int radius) {
  if (radius < 0) throw InvalidArgument("box_mean: radius must be >= 0");
  if (in.width != out.width || in.height != out.height)
    throw InvalidArgument("box_mean: input and output shapes differ");
  if (in.type != PixelType::f32 && radius > 63)
    throw InvalidArgument("box_mean: radius above 63 would overflow integer sums");
  switch (in.type) {
    case PixelType::u8:
      box_mean_t<std::uint8_t, std::int32_t>(in.as<std::uint8_t>(), out, radius);
      break;
    case PixelType::u16:
      box_mean_t<std::uint16_t, std::int32_t>(in.as<std::uint16_t>(), out, radius);
      break;
    case PixelType::f32: box_mean_t<float, double>(in.as<float>(), out, radius); break;
  }
}

}  // namespace irnuc
