// SPDX-License-Identifier: Apache-2.0
// Reading and writing static bad-pixel maps (PNG/PGM/TIFF images or npy masks; nonzero = bad).
#pragma once

#include <cstdint>
#include <string>

#include "irnuc/frame.hpp"

namespace irnuc {

/// Reads a map: any one-frame image read_image reads (PNG, PGM, TIFF, npy bool/uint8/uint16/
/// float32); nonzero (or NaN) samples are bad (1), others 0. IoError/DataError naming the file
/// when it cannot be read, InvalidArgument when it holds more than one frame.
Frame<std::uint8_t> read_bad_pixel_map(const std::string& path);

/// read_bad_pixel_map for width×height frames: InvalidArgument naming the file when its shape
/// differs.
Frame<std::uint8_t> load_bad_pixel_map(const std::string& path, int width, int height);

/// A note when `bad` of the map's `pixels` (Corrector::static_bad_pixels() once the map is set)
/// are more than half (the map is likely inverted), else empty. O(1).
std::string bad_pixel_map_note(const std::string& path, long long bad, long long pixels);

/// Writes a map of BadPixelKind codes: .npy as uint8 codes (0 good, 1 dead, 2 hot, 3 blinking),
/// .png/.pgm/.tif as 8-bit images with the codes times 85 (visible: 85, 170, 255). Through a
/// temporary and rename. InvalidArgument for another extension.
void save_bad_pixel_map(const std::string& path, ConstView<std::uint8_t> map);

}  // namespace irnuc
