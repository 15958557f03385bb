// SPDX-License-Identifier: Apache-2.0
// Reading and writing static bad-pixel maps (see bad_pixel_io.hpp).
#include "irnuc/pipeline/bad_pixel_io.hpp"

#include <cmath>

#include <fmt/format.h>

#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "job_output.hpp"

namespace irnuc {

Frame<std::uint8_t> read_bad_pixel_map(const std::string& path) {
  const Frame<float> img = read_image(path);
  // read_image takes the first page of a TIFF or frame of an npy: a stack given as a map is
  // refused rather than cut to its first frame without a word.
  const std::int64_t frames = open_sequence(path)->info().frames;
  if (frames > 1)
    throw InvalidArgument(
        "a bad-pixel map is one image, but this file holds " + std::to_string(frames) + " frames",
        {path});
  Frame<std::uint8_t> m(img.width(), img.height());
  for (std::size_t i = 0; i < m.pixels(); ++i) {
    const float v = img.data()[i];
    m.data()[i] = (v != 0.0f || std::isnan(v)) ? 1 : 0;
  }
  return m;
}

Frame<std::uint8_t> load_bad_pixel_map(const std::string& path, int width, int height) {
  Frame<std::uint8_t> m = read_bad_pixel_map(path);
  if (m.width() != width || m.height() != height)
    throw InvalidArgument("bad-pixel map " + path + " is " + std::to_string(m.width()) + "x" +
                          std::to_string(m.height()) + " but the frames are " +
                          std::to_string(width) + "x" + std::to_string(height));
  return m;
}

std::string bad_pixel_map_note(const std::string& path, long long bad, long long pixels) {
  const double share = static_cast<double>(bad) / static_cast<double>(pixels);
  if (share <= 0.5) return {};
  return fmt::format(
      "the bad-pixel map {} marks {:.1f} % of the pixels bad (nonzero = bad): is it inverted?",
      path, 100.0 * share);
}

void save_bad_pixel_map(const std::string& path, ConstView<std::uint8_t> map) {
  const std::string e = file_extension(path);
  const bool image = e == ".png" || e == ".pgm" || e == ".tif" || e == ".tiff";
  if (!image && e != ".npy")
    throw InvalidArgument("bad-pixel map " + path +
                          ": the extension must be .png, .pgm, .tif or .npy");
  Frame<std::uint8_t> out(map.width, map.height);
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x)
      out(x, y) = static_cast<std::uint8_t>(image ? map(x, y) * 85 : map(x, y));
  if (!image) {
    // One map is one (H, W) array, as NumPy users index it, not a sequence of one frame.
    std::string hdr = "{'descr': '|u1', 'fortran_order': False, 'shape': (" +
                      std::to_string(map.height) + ", " + std::to_string(map.width) + "), }";
    hdr.append(63 - (10 + hdr.size()) % 64, ' ');  // the data starts 64-byte aligned
    hdr += '\n';
    const char magic[8] = {'\x93', 'N', 'U', 'M', 'P', 'Y', 1, 0};
    const unsigned char len[2] = {static_cast<unsigned char>(hdr.size() & 0xff),
                                  static_cast<unsigned char>(hdr.size() >> 8)};
    OutputFile f(path);
    f.write(magic, sizeof magic);
    f.write(len, sizeof len);
    f.write(hdr.data(), hdr.size());
    f.write(out.data(), out.pixels());
    f.commit();
    return;
  }
  auto w = create_sequence(path, map.width, map.height, PixelType::u8);
  w->write(out.view());
  w->commit();
}

}  // namespace irnuc
