// SPDX-License-Identifier: Apache-2.0
// Shared by the libFuzzer targets: one scratch file or folder per process (removed at exit, so
// fuzzing leaves nothing in TMPDIR), and a drain that touches every sample of every frame.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "irnuc/io.hpp"

namespace fuzz {

/// TMPDIR/irnuc-fuzz-PID + suffix; removed (recursively) when the process exits normally.
inline std::string scratch(const std::string& suffix) {
  static std::string base;
  if (base.empty()) {
    const char* dir = std::getenv("TMPDIR");
    base = std::string(dir && *dir ? dir : "/tmp") + "/irnuc-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(base);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(base, ec);
    });
  }
  return base + "/in" + suffix;
}

inline bool put_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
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

/// Touches every sample so the sanitizers see any view that points outside its buffer.
inline double drain(irnuc::SequenceReader& r, int max_frames = 64) {
  double sum = 0;
  irnuc::AnyConstView v;
  for (int k = 0; k < max_frames && r.next(v); ++k) {
    const std::size_t row = static_cast<std::size_t>(v.width) * irnuc::pixel_size(v.type);
    const std::size_t stride = static_cast<std::size_t>(v.stride) * irnuc::pixel_size(v.type);
    const auto* p = static_cast<const unsigned char*>(v.data);
    for (int y = 0; y < v.height; ++y)
      for (std::size_t x = 0; x < row; ++x) sum += p[static_cast<std::size_t>(y) * stride + x];
  }
  return sum;
}

/// Readers' ceiling for fuzzing: keeps libFuzzer's memory limit for real findings.
inline irnuc::RawHints hints() {
  irnuc::RawHints h;
  h.max_pixels = std::int64_t{1} << 22;
  return h;
}

}  // namespace fuzz
