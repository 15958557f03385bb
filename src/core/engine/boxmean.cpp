// SPDX-License-Identifier: Apache-2.0
// Clipped-window local mean (eq. 4) on the window-sum engine: the Kalman kernel's SIMD local
// mean for u8/u16, the engine's running order for f32.
#include "irnuc/boxmean.hpp"

#include <cstdint>
#include <vector>

#include <hwy/highway.h>

#include "engine/kalman_kernel.hpp"
#include "engine/window_sums-inl.hpp"
#include "irnuc/error.hpp"

namespace irnuc {

void box_mean(AnyConstView in, FrameView<float> out, int radius) {
  if (radius < 0) throw InvalidArgument("box_mean: radius must be >= 0");
  if (in.width != out.width || in.height != out.height)
    throw InvalidArgument("box_mean: input and output shapes differ");
  if (in.type != PixelType::f32 && radius > 63)
    throw InvalidArgument("box_mean: radius above 63 would overflow integer sums");
  if (in.type != PixelType::f32) {
    // Exact integer sums: any order gives the same window sums, and the kernel's quotient is
    // the correctly rounded float of sum/count, as double(sum)/count rounded to float is.
    detail::KalmanWorkspace ws(in.width, radius);
    detail::kalman_local_mean(in, out, radius, 0, in.height, ws);
    return;
  }
  namespace wsum = detail::HWY_NAMESPACE::wsum;
  std::vector<double> col(static_cast<std::size_t>(in.width));
  wsum::RunningFrame(in.as<float>(), radius, col.data(), nullptr,
                     [&](int y, int rows, auto&& sums) {
                       float* o = out.row(y);
                       sums([&](int x, double s, double, int cols) {
                         o[x] = static_cast<float>(s / (rows * cols));
                       });
                     });
}

}  // namespace irnuc
