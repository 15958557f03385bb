// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes read as one sequence format (IRNUC_FUZZ_EXT), every frame.
// Only irnuc's own errors are an accepted outcome; a crash, a sanitizer report, another
// exception type or an allocation beyond libFuzzer's limit is a finding.
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "irnuc/io.hpp"

namespace {

// One scratch file per fuzzing process, named with the format's extension.
const std::string& scratch_path() {
  static const std::string p = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/irnuc-fuzz-" + std::to_string(::getpid()) +
           IRNUC_FUZZ_EXT;
  }();
  return p;
}

bool put_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  std::size_t done = 0;
  while (done < size) {
    const ssize_t k = ::write(fd, data + done, size - done);
    if (k <= 0) break;
    done += static_cast<std::size_t>(k);
  }
  ::close(fd);
  return done == size;
}

// Touches every sample so the sanitizers see any view that points outside its buffer.
double drain(irnuc::SequenceReader& r) {
  double sum = 0;
  irnuc::AnyConstView v;
  for (int k = 0; k < 64 && r.next(v); ++k) {
    const std::size_t row = static_cast<std::size_t>(v.width) * irnuc::pixel_size(v.type);
    const std::size_t stride = static_cast<std::size_t>(v.stride) * irnuc::pixel_size(v.type);
    const auto* p = static_cast<const unsigned char*>(v.data);
    for (int y = 0; y < v.height; ++y)
      for (std::size_t x = 0; x < row; ++x) sum += p[static_cast<std::size_t>(y) * stride + x];
  }
  return sum;
}

irnuc::RawHints fuzz_hints() {
  irnuc::RawHints h;
  h.max_pixels = std::int64_t{1} << 22;  // keeps libFuzzer's 2 GB limit for real findings
  return h;
}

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
