// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes read as one sequence format (IRNUC_FUZZ_EXT), every frame.
// Only irnuc's own errors are an accepted outcome; a crash, a sanitizer report, another
// exception type or an allocation beyond libFuzzer's limit is a finding.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fuzz_util.hpp"
#include "irnuc/io.hpp"

namespace {

const std::string& scratch_path() {
  static const std::string p = fuzz::scratch(IRNUC_FUZZ_EXT);
  return p;
}

using fuzz::drain;
using fuzz::put_file;
irnuc::RawHints fuzz_hints() { return fuzz::hints(); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  volatile double sink = 0;
#ifdef IRNUC_FUZZ_RAW
  // Raw: the first 8 bytes choose the layout, the rest is the file (and the stream).
  if (size < 8) return 0;
  irnuc::RawHints h = fuzz_hints();
  h.width = 1 + data[0] % 64;
  h.height = 1 + data[1] % 64;
  h.type = static_cast<irnuc::PixelType>(data[2] % 3);
  h.big_endian = data[3] & 1;
  h.file_header = data[4] | (data[5] & 0x3) << 8;
  h.frame_header = data[6] | (data[7] & 0x3) << 8;
  data += 8;
  size -= 8;
  if (!put_file(scratch_path(), data, size)) return 0;
  try {
    auto r = irnuc::open_sequence(scratch_path(), h);
    sink = sink + drain(*r);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  if (std::FILE* f = ::fmemopen(const_cast<std::uint8_t*>(data), size, "rb")) {
    try {
      auto r = irnuc::open_raw_stream(f, h, "fuzz");
      sink = sink + drain(*r);
    } catch (const std::runtime_error&) {
    } catch (const std::invalid_argument&) {
    }
    std::fclose(f);
  }
#else
  if (!put_file(scratch_path(), data, size)) return 0;
  try {
    auto r = irnuc::open_sequence(scratch_path(), fuzz_hints());
    sink = sink + drain(*r);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
#ifdef IRNUC_FUZZ_CALIBRATION
  try {
    const irnuc::Calibration c = irnuc::load_calibration(scratch_path());
    sink = sink + c.gain.data()[0];
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
#endif
#endif
  (void)sink;
  return 0;
}
