// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes as a .irnuc state file, loaded, restored and run for one
// frame. A refusal (DataError, InvalidArgument) is fine; a crash, a sanitizer report or a
// non-finite output from an accepted state is a finding (issue 21, items 1, 3 and 4).
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "fuzz_util.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = fuzz::scratch(".irnuc");
  if (!fuzz::put_file(path, data, size)) return 0;
  std::unique_ptr<irnuc::Corrector> c;
  try {
    const irnuc::SavedState s = irnuc::load_state_file(path);
    if (static_cast<long long>(s.width) * s.height > (1 << 16)) return 0;  // keeps runs fast
    c = irnuc::restore_corrector(s, {}, {});
  } catch (const irnuc::DataError&) {
    return 0;
  } catch (const irnuc::InvalidArgument&) {
    return 0;
  }
  // A frame of 16-bit values like a camera's, deterministic in the input.
  irnuc::Frame<std::uint16_t> in(c->width(), c->height());
  for (std::size_t i = 0; i < in.pixels(); ++i)
    in.data()[i] = static_cast<std::uint16_t>(3000 + (i * 2654435761u + size) % 1200);
  irnuc::Frame<float> out(c->width(), c->height());
  try {
    c->process(in.view(), out.view());
  } catch (const irnuc::DataError&) {
    return 0;
  }
  for (std::size_t i = 0; i < out.pixels(); ++i)
    if (!std::isfinite(out.data()[i])) __builtin_trap();  // an accepted state gave NaN/Inf
  return 0;
}
