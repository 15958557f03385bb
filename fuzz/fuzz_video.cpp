// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes as a video file, demuxed and decoded by libav through a
// custom AVIO on the memory buffer (no file), every frame drained.
#include <cstdint>
#include <span>
#include <stdexcept>

#include "fuzz_util.hpp"
#include "irnuc/video.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool once = [] {
    irnuc::enable_video();  // FFmpeg's log goes to the error messages, not stderr
    return true;
  }();
  (void)once;
  volatile double sink = 0;
  try {
    auto r = irnuc::open_video_memory(std::span<const unsigned char>(data, size), "fuzz",
                                      fuzz::hints().max_pixels);
    sink = sink + fuzz::drain(*r, 16);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  (void)sink;
  return 0;
}
