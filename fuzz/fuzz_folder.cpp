// SPDX-License-Identifier: Apache-2.0
// libFuzzer targets: an image folder (fuzz_folder: byte 0 picks PNG or PGM and 1–4 files, the
// rest is split evenly among them) and a --bad-pixels map (fuzz_badpixels: byte 0 picks the
// image format; the map is read as the CLI reads it, set on a corrector and one frame run).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "fuzz_util.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"

namespace {

const char* const kExt[] = {".png", ".pgm", ".tif", ".npy"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  volatile double sink = 0;
#ifdef IRNUC_FUZZ_BADPIXELS
  const std::string path = fuzz::scratch(kExt[data[0] % 4]);
  if (!fuzz::put_file(path, data + 1, size - 1)) return 0;
  try {
    const irnuc::Frame<float> img = irnuc::read_image(path);
    if (img.pixels() > (1u << 16)) return 0;
    // As the CLI's load_bad_pixel_map: nonzero or NaN is bad.
    irnuc::Frame<std::uint8_t> map(img.width(), img.height());
    for (std::size_t i = 0; i < map.pixels(); ++i)
      map.data()[i] = (img.data()[i] != 0.0f || std::isnan(img.data()[i])) ? 1 : 0;
    auto c = irnuc::make_corrector("cs", img.width(), img.height());
    c->set_bad_pixels(map.view());
    irnuc::Frame<std::uint16_t> in(img.width(), img.height());
    for (std::size_t i = 0; i < in.pixels(); ++i)
      in.data()[i] = static_cast<std::uint16_t>(1000 + i % 97);
    irnuc::Frame<float> out(img.width(), img.height());
    c->process(in.view(), out.view());
    for (std::size_t i = 0; i < out.pixels(); ++i)
      if (!std::isfinite(out.data()[i])) __builtin_trap();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
#else
  const bool png = data[0] & 1;
  const int files = 1 + (data[0] >> 1) % 4;
  ++data;
  --size;
  const std::string dir = fuzz::scratch("-folder");
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  const std::size_t part = size / static_cast<std::size_t>(files);
  for (int k = 0; k < files; ++k) {
    const std::size_t n = k + 1 == files ? size - part * static_cast<std::size_t>(k) : part;
    const std::string f = dir + "/f" + std::to_string(k) + (png ? ".png" : ".pgm");
    if (!fuzz::put_file(f, data + part * static_cast<std::size_t>(k), n)) return 0;
  }
  try {
    auto r = irnuc::open_sequence(dir, fuzz::hints());
    sink = sink + fuzz::drain(*r);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
#endif
  (void)sink;
  return 0;
}
