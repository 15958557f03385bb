// SPDX-License-Identifier: Apache-2.0
// PGM still images: parsing P5 (binary) and P2 (ASCII) gray Netpbm files, and P5 encoding.
#include <algorithm>
#include <cctype>
#include <cerrno>

#include "io_internal.hpp"

namespace irnuc::io_detail {

namespace {

class PgmCursor {
 public:
  PgmCursor(const std::vector<unsigned char>& d, std::size_t pos, const std::string& path,
            std::int64_t frame)
      : d_(d), i_(pos), path_(path), frame_(frame) {}
  void skip_space_and_comments() {
    while (i_ < d_.size()) {
      if (d_[i_] == '#') {
        while (i_ < d_.size() && d_[i_] != '\n' && d_[i_] != '\r') ++i_;
      } else if (std::isspace(d_[i_])) {
        ++i_;
      } else {
        break;
      }
    }
  }
  // Returns -1 at the end of the data.
  std::int64_t number(const char* what) {
    skip_space_and_comments();
    if (i_ >= d_.size()) return -1;
    if (!std::isdigit(d_[i_]))
      throw DataError(std::string("corrupt PGM: expected a number for ") + what, {path_, frame_});
    std::int64_t v = 0;
    while (i_ < d_.size() && std::isdigit(d_[i_])) {
      v = v * 10 + (d_[i_++] - '0');
      if (v > (std::int64_t{1} << 40))
        throw DataError(std::string("corrupt PGM: ") + what + " is too large", {path_, frame_});
    }
    return v;
  }
  std::size_t pos() const { return i_; }
  void advance(std::size_t n) { i_ += n; }

 private:
  const std::vector<unsigned char>& d_;
  std::size_t i_;
  const std::string& path_;
  std::int64_t frame_;
};

void read_whole(const std::string& path, std::int64_t frame, std::vector<unsigned char>& out) {
  FilePtr f = open_read(path, frame);
  out.clear();
  unsigned char chunk[1 << 16];
  for (;;) {
    const std::size_t k = std::fread(chunk, 1, sizeof chunk, f.get());
    out.insert(out.end(), chunk, chunk + k);
    if (k < sizeof chunk) {
      if (std::ferror(f.get())) throw_os(path, "read error", errno, frame);
      break;
    }
  }
}

}  // namespace

void decode_pgm(const std::string& path, ImageBuffer& img, std::int64_t frame) {
  std::vector<unsigned char>& d = img.scratch;
  read_whole(path, frame, d);
  if (d.size() < 2 || d[0] != 'P' || (d[1] != '5' && d[1] != '2'))
    throw DataError(d.size() >= 2 && d[0] == 'P' && d[1] >= '1' && d[1] <= '7'
                        ? std::string("unsupported Netpbm kind P") + static_cast<char>(d[1]) +
                              " (irnuc reads gray PGM: P5 binary or P2 ASCII)"
                        : std::string("not a PGM file (bad magic)"),
                    {path, frame});
  const bool ascii = d[1] == '2';
  PgmCursor cur(d, 2, path, frame);
  const std::int64_t w = cur.number("width"), h = cur.number("height"),
                     maxval = cur.number("maxval");
  if (w < 0 || h < 0 || maxval < 0) throw DataError("truncated PGM header", {path, frame});
  if (!shape_ok(w, h))
    throw DataError("unsupported PGM size " + std::to_string(w) + "x" + std::to_string(h),
                    {path, frame});
  if (maxval < 1 || maxval > 65535)
    throw DataError("PGM maxval " + std::to_string(maxval) + " is outside 1..65535", {path, frame});
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.type = maxval < 256 ? PixelType::u8 : PixelType::u16;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const std::size_t ps = pixel_size(img.type);
  // The raster is uncompressed: check that the file holds it before allocating for it.
  const std::size_t rest = d.size() - std::min(d.size(), cur.pos());
  if (ascii && n > rest)  // each ASCII sample takes at least a digit
    throw DataError("truncated: the header declares " + std::to_string(w) + "x" +
                        std::to_string(h) + " = " + std::to_string(n) + " samples but only " +
                        std::to_string(rest) + " bytes follow it",
                    {path, frame});
  if (!ascii && n * ps > rest)
    throw DataError("truncated: expected " + std::to_string(n * ps) + " bytes of pixels, got " +
                        std::to_string(rest > 0 ? rest - 1 : 0) + " (the header declares " +
                        std::to_string(w) + "x" + std::to_string(h) + ")",
                    {path, frame});
  img.pixels.resize(n * ps);
  if (!ascii) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (cur.pos() < d.size() && !std::isspace(d[cur.pos()]))
      throw DataError("corrupt PGM header: no whitespace after maxval", {path, frame});
    const std::size_t start = cur.pos() + 1;
    const std::size_t need = n * ps;
    const std::size_t have = d.size() > start ? d.size() - start : 0;
    if (cur.pos() >= d.size() || have < need)
      throw DataError("truncated: expected " + std::to_string(need) + " bytes of pixels, got " +
                          std::to_string(have),
                      {path, frame});
    copy_samples(d.data() + start, img.pixels.data(), n, ps, ps > 1 && kLittleHost);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t v = cur.number("a sample");
    if (v < 0)
      throw DataError(
          "truncated: expected " + std::to_string(n) + " samples, got " + std::to_string(i),
          {path, frame});
    if (v > maxval)
      throw DataError("sample " + std::to_string(v) + " exceeds maxval " + std::to_string(maxval),
                      {path, frame});
    if (ps == 1)
      img.pixels[i] = static_cast<unsigned char>(v);
    else
      reinterpret_cast<std::uint16_t*>(img.pixels.data())[i] = static_cast<std::uint16_t>(v);
  }
}

void encode_pgm(std::FILE* f, const std::string& path, std::int64_t frame, PixelType t,
                const void* pixels, int w, int h) {
  const std::string head = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n" +
                           (t == PixelType::u16 ? "65535" : "255") + "\n";
  write_all(f, head.data(), head.size(), path, frame);
  const std::size_t n = static_cast<std::size_t>(w) * h;
  if (t == PixelType::u8 || !kLittleHost) {
    write_all(f, pixels, n * pixel_size(t), path, frame);
    return;
  }
  std::vector<unsigned char> be(n * 2);  // Netpbm 16-bit samples are big-endian
  copy_samples(pixels, be.data(), n, 2, true);
  write_all(f, be.data(), be.size(), path, frame);
}

}  // namespace irnuc::io_detail
