// SPDX-License-Identifier: Apache-2.0
// Reading and writing static bad-pixel maps (see bad_pixel_io.hpp).
#include "bad_pixel_io.hpp"

#include <cmath>

#include "cli_common.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

namespace irnuc::cli {

Frame<std::uint8_t> load_bad_pixel_map(const std::string& path, int width, int height) {
  const Frame<float> img = read_image(path);
  if (img.width() != width || img.height() != height)
    throw InvalidArgument("bad-pixel map " + path + " is " + std::to_string(img.width()) + "x" +
                          std::to_string(img.height()) + " but the frames are " +
                          std::to_string(width) + "x" + std::to_string(height));
  Frame<std::uint8_t> m(width, height);
  for (std::size_t i = 0; i < m.pixels(); ++i) {
    const float v = img.data()[i];
    m.data()[i] = (v != 0.0f || std::isnan(v)) ? 1 : 0;
  }
  return m;
}

void save_bad_pixel_map(const std::string& path, ConstView<std::uint8_t> map) {
  const std::string e = extension(path);
  const bool image = e == ".png" || e == ".pgm" || e == ".tif" || e == ".tiff";
  if (!image && e != ".npy")
    throw InvalidArgument("bad-pixel map " + path +
                          ": the extension must be .png, .pgm, .tif or .npy");
  Frame<std::uint8_t> out(map.width, map.height);
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x)
      out(x, y) = static_cast<std::uint8_t>(image ? map(x, y) * 85 : map(x, y));
  auto w = create_sequence(path, map.width, map.height, PixelType::u8);
  w->write(out.view());
  w->commit();
}

}  // namespace irnuc::cli
