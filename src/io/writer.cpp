// SPDX-License-Identifier: Apache-2.0
// The writer skeleton every format's writer derives from: shape checks, conversion, display
// stretch and commit/abandon.
#include <algorithm>
#include <cerrno>

#include "io_internal.hpp"

namespace irnuc::io_detail {

void write_all(std::FILE* f, const void* data, std::size_t n, const std::string& path,
               std::int64_t frame) {
  if (n && std::fwrite(data, 1, n, f) != n) throw_os(path, "write failed", errno, frame);
}

void write_zeros(std::FILE* f, std::uint64_t n, const std::string& path, std::int64_t frame) {
  static const unsigned char zeros[4096] = {};
  while (n) {
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, sizeof zeros));
    write_all(f, zeros, k, path, frame);
    n -= k;
  }
}

// ---- WriterBase ----

WriterBase::WriterBase(std::string path, int width, int height, PixelType type, bool big_endian)
    : path_(std::move(path)), width_(width), height_(height), type_(type), big_endian_(big_endian) {
  if (!shape_ok(width, height))
    throw InvalidArgument("invalid frame shape " + std::to_string(width) + "x" +
                              std::to_string(height) + " (each side 1..1048576)",
                          {path_});
}

void WriterBase::write(AnyConstView frame) {
  if (committed_) throw InvalidArgument("write() after commit()", {path_, written_});
  if (failed_) throw InvalidArgument("write() after an earlier failure", {path_, written_});
  if (frame.data == nullptr || frame.width != width_ || frame.height != height_ ||
      frame.stride < frame.width)
    throw InvalidArgument("frame is " + std::to_string(frame.width) + "x" +
                              std::to_string(frame.height) + ", the sequence is " +
                              std::to_string(width_) + "x" + std::to_string(height_),
                          {path_, written_});
  if (display_) frame = display_->apply(frame, display_buf_);
  const bool native = pixel_size(type_) == 1 || big_endian_ != kLittleHost;
  const unsigned char* bytes;
  if (frame.type == type_ && frame.stride == frame.width && native) {
    bytes = static_cast<const unsigned char*>(frame.data);
  } else {
    buf_.resize(static_cast<std::size_t>(frame.width) * frame.height * pixel_size(type_));
    convert_frame(frame, type_, big_endian_, buf_.data());
    bytes = buf_.data();
  }
  try {
    put_frame(bytes, written_);
  } catch (...) {
    failed_ = true;
    abandon();
    throw;
  }
  ++written_;
}

void WriterBase::set_display(const DisplayStretch& s) {
  if (s.mode == DisplayStretch::Mode::preset || s.mode == DisplayStretch::Mode::none) {
    display_.reset();
    return;
  }
  if (type_ == PixelType::f32)
    throw InvalidArgument(
        "a display stretch needs 8 or 16-bit output, not float32 (give "
        "--out-dtype u8 or u16, or --display none)",
        {path_});
  display_ = std::make_unique<DisplayMapper>(s, type_ == PixelType::u8 ? 255.0 : 65535.0);
}

void check_no_display(const RawHints& hints, const std::string& path, const char* format) {
  if (hints.display.mode != DisplayStretch::Mode::preset &&
      hints.display.mode != DisplayStretch::Mode::none)
    throw InvalidArgument(std::string("a display stretch is for viewing: ") + format +
                              " output stores the values as they are (--display applies to "
                              "video, PNG, PGM and 8/16-bit TIFF)",
                          {path});
}

void WriterBase::commit() {
  if (committed_) return;
  if (failed_) throw InvalidArgument("commit() after an earlier failure", {path_});
  try {
    finish(written_);
  } catch (...) {
    failed_ = true;
    abandon();
    throw;
  }
  committed_ = true;
}

}  // namespace irnuc::io_detail
