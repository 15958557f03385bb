// SPDX-License-Identifier: Apache-2.0
// PNG still images through libpng: decoding (gray; RGB/palette reduced to gray) and encoding.
#include <png.h>
#include <sys/stat.h>

#include <cerrno>
#include <csetjmp>
#include <cstring>

#include "io_internal.hpp"

namespace irnuc::io_detail {

namespace {

// ---- PNG decoding ----
// libpng reports errors by longjmp. The setjmp functions below hold no objects with destructors
// of their own; everything they touch lives in the caller.

struct PngRead {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char msg[256] = "";
  png_uint_32 width = 0, height = 0;
  int depth = 0, channels = 0;
  std::size_t row_bytes = 0;
  std::uint64_t stored_bytes = 0;  // the inflated size of the image data (filter bytes included)
  std::vector<unsigned char>* gray = nullptr;    // gray images decode straight into this
  std::vector<unsigned char>* colour = nullptr;  // others are staged here, then reduced
  std::vector<unsigned char>* buf = nullptr;     // the one used
  std::vector<png_bytep> rows;
  ~PngRead() { png_destroy_read_struct(&png, &info, nullptr); }
};

void png_error_cb(png_structp png, png_const_charp m) {
  auto* c = static_cast<PngRead*>(png_get_error_ptr(png));
  std::snprintf(c->msg, sizeof c->msg, "%s", m);
  png_longjmp(png, 1);
}
void png_warning_cb(png_structp, png_const_charp) {}

// Returns false with c.msg set on a libpng error. Reads the header and sets up the gray
// transformations; nothing of the image's size is allocated yet.
bool png_read_header(PngRead& c, std::FILE* f) {
  if (setjmp(png_jmpbuf(c.png))) return false;
  png_init_io(c.png, f);
  png_set_user_limits(c.png, 1u << 20, 1u << 20);
  png_read_info(c.png, c.info);
  int bit_depth = 0, color = 0;
  png_get_IHDR(c.png, c.info, &c.width, &c.height, &bit_depth, &color, nullptr, nullptr, nullptr);
  // The zlib stream inflates to one filter byte plus the packed samples of each row.
  c.stored_bytes =
      static_cast<std::uint64_t>(c.height) *
      (1 + (std::uint64_t{c.width} * png_get_channels(c.png, c.info) * bit_depth + 7) / 8);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(c.png);
  if (color == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(c.png);
  if (bit_depth == 16 && kLittleHost) png_set_swap(c.png);
  png_set_interlace_handling(c.png);
  png_read_update_info(c.png, c.info);
  c.depth = png_get_bit_depth(c.png, c.info);
  c.channels = png_get_channels(c.png, c.info);
  c.row_bytes = png_get_rowbytes(c.png, c.info);
  return true;
}

// Returns false with c.msg set on a libpng error (the buffers are sized by the caller).
bool png_read_pixels(PngRead& c) {
  if (setjmp(png_jmpbuf(c.png))) return false;
  png_read_image(c.png, c.rows.data());
  png_read_end(c.png, nullptr);
  return true;
}

template <class T>
T gray_of(const T* p, int channels) {
  if (channels <= 2) return p[0];  // gray, gray+alpha
  const T r = p[0], g = p[1], b = p[2];
  if (r == g && g == b) return r;  // gray stored as colour: exact
  // ITU-R BT.601 luma, rounded.
  return static_cast<T>((299u * r + 587u * g + 114u * b + 500u) / 1000u);
}

template <class T>
void to_gray(const PngRead& c, unsigned char* out) {
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  const T* src = reinterpret_cast<const T*>(c.buf->data());
  T* dst = reinterpret_cast<T*>(out);
  for (std::size_t i = 0; i < n; ++i) dst[i] = gray_of(src + i * c.channels, c.channels);
}

}  // namespace

void decode_png(const std::string& path, ImageBuffer& img, std::int64_t frame,
                std::int64_t max_pixels) {
  FilePtr f = open_read(path, frame);
  unsigned char sig[8] = {};
  const std::size_t got = std::fread(sig, 1, 8, f.get());
  if (got < 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw DataError("not a PNG file (bad signature)", {path, frame});
  struct stat st {};
  const std::uint64_t file_size =
      ::fstat(::fileno(f.get()), &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
  std::rewind(f.get());
  PngRead c;
  c.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &c, png_error_cb, png_warning_cb);
  if (c.png) c.info = png_create_info_struct(c.png);
  if (!c.png || !c.info) throw std::bad_alloc();
  c.gray = &img.pixels;
  c.colour = &img.scratch;
  auto fail = [&] {
    std::string m = c.msg;
    if (m.find("Read Error") != std::string::npos || m.find("Not enough") != std::string::npos ||
        std::feof(f.get()))
      m = "truncated or unreadable PNG (" + m + ")";
    throw DataError(m, {path, frame});
  };
  if (!png_read_header(c, f.get())) fail();
  if (!shape_ok(c.width, c.height))
    throw DataError(
        "unsupported image size " + std::to_string(c.width) + "x" + std::to_string(c.height),
        {path, frame});
  check_ceiling(c.width, c.height, max_pixels, "PNG image", path, frame);
  // Deflate cannot expand data more than 1032:1 (a 258-byte match per two bits), so a file of
  // S bytes never holds more than about 1032·S bytes of image: refuse a header that claims more
  // before allocating for it (file_size 0: unknown, e.g. a pipe, left to libpng).
  constexpr std::uint64_t kDeflateMaxRatio = 1032;
  if (file_size > 0 && c.stored_bytes > kDeflateMaxRatio * file_size + 4096)
    throw DataError("PNG header declares " + std::to_string(c.width) + "x" +
                        std::to_string(c.height) + " (" + std::to_string(c.stored_bytes) +
                        " bytes of image data), more than a " + std::to_string(file_size) +
                        "-byte file can hold even at deflate's maximum ratio 1032:1",
                    {path, frame});
  c.buf = c.channels == 1 ? c.gray : c.colour;
  c.buf->resize(c.row_bytes * c.height);
  c.rows.resize(c.height);
  for (png_uint_32 y = 0; y < c.height; ++y) c.rows[y] = c.buf->data() + y * c.row_bytes;
  if (!png_read_pixels(c)) fail();
  img.width = static_cast<int>(c.width);
  img.height = static_cast<int>(c.height);
  img.type = c.depth == 16 ? PixelType::u16 : PixelType::u8;
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  if (c.channels == 1) return;
  img.pixels.resize(n * pixel_size(img.type));
  if (c.depth == 16)
    to_gray<std::uint16_t>(c, img.pixels.data());
  else
    to_gray<std::uint8_t>(c, img.pixels.data());
}

namespace {

// ---- PNG encoding ----

struct PngWrite {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char msg[256] = "";
  int err = 0;  // errno when libpng gave up (its write callback reports no cause)
  ~PngWrite() { png_destroy_write_struct(&png, &info); }
};

void png_write_error_cb(png_structp png, png_const_charp m) {
  auto* c = static_cast<PngWrite*>(png_get_error_ptr(png));
  c->err = errno;
  std::snprintf(c->msg, sizeof c->msg, "%s", m);
  png_longjmp(png, 1);
}

bool png_encode_steps(PngWrite& c, std::FILE* f, int depth, const unsigned char* px, int w, int h) {
  if (setjmp(png_jmpbuf(c.png))) return false;
  png_init_io(c.png, f);
  // IR frames are noisy and compress poorly: favour speed.
  png_set_compression_level(c.png, 1);
  png_set_IHDR(c.png, c.info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), depth,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(c.png, c.info);
  if (depth == 16 && kLittleHost) png_set_swap(c.png);
  const std::size_t row = static_cast<std::size_t>(w) * (depth / 8);
  for (int y = 0; y < h; ++y) png_write_row(c.png, px + static_cast<std::size_t>(y) * row);
  png_write_end(c.png, nullptr);
  return true;
}

}  // namespace

void encode_png(std::FILE* f, const std::string& path, std::int64_t frame, PixelType t,
                const void* pixels, int w, int h) {
  PngWrite c;
  c.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &c, png_write_error_cb, png_warning_cb);
  if (c.png) c.info = png_create_info_struct(c.png);
  if (!c.png || !c.info) throw std::bad_alloc();
  errno = 0;
  if (!png_encode_steps(c, f, t == PixelType::u16 ? 16 : 8,
                        static_cast<const unsigned char*>(pixels), w, h)) {
    std::string m = std::string("cannot write PNG: ") + c.msg;
    if (c.err) m += std::string(": ") + std::strerror(c.err);
    throw IoError(m, {path, frame});
  }
}

}  // namespace irnuc::io_detail
