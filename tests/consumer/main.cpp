// SPDX-License-Identifier: Apache-2.0
// Downstream use of an installed irnuc: build a corrector from the registry and run one frame;
// with video, enable irnuc::video (its FFmpeg link dependencies must resolve for a consumer).
#include <cstdio>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "irnuc/video.hpp"
#endif

int main() {
#ifdef IRNUC_HAVE_VIDEO
  irnuc::enable_video();
  if (!irnuc::video_enabled()) return 1;
#endif
  auto c = irnuc::make_corrector("kalman", 8, 4, {{"mask", 3}});
  std::vector<std::uint16_t> in(32, 1000);
  std::vector<float> out(32);
  c->process(irnuc::ConstView<std::uint16_t>(in.data(), 8, 4),
             irnuc::FrameView<float>(out.data(), 8, 4));
  std::printf("%zu methods, out[0] = %g\n", irnuc::methods().size(), out[0]);
  return out[0] > 999.0f && out[0] < 1001.0f ? 0 : 1;
}
