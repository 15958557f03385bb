// SPDX-License-Identifier: Apache-2.0
// Multi-page TIFF through libtiff: gray 8/16-bit unsigned and 32-bit float, strips or tiles.
// libtiff reports errors through callbacks; they are collected per file and rethrown as
// DataError after the failing call returns (exceptions must not cross the C library).
#include <sys/stat.h>
#include <tiffio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <mutex>

#include "io_internal.hpp"

namespace irnuc::io_detail {

namespace {

struct TiffErrors {
  std::string file;  // libtiff often passes the file name as the "module": already in the context
  std::string text;
  bool any = false;
  void add(const char* module, const char* fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    if (text.size() > 600) return;
    if (any) text += "; ";
    if (module && *module && file != module) text += std::string(module) + ": ";
    const char* msg = buf;
    if (!file.empty() && std::strncmp(buf, file.c_str(), file.size()) == 0 &&
        std::strncmp(buf + file.size(), ": ", 2) == 0)
      msg += file.size() + 2;
    text += msg;
    any = true;
  }
  /// take(), plus the OS error when the failing call set errno (libtiff's messages omit it).
  std::string take_os(const std::string& fallback) {
    const int e = errno;
    std::string t = take(fallback);
    if (e) t += std::string(": ") + std::strerror(e);
    return t;
  }
  std::string take(const std::string& fallback) {
    std::string t = any ? text : fallback;
    text.clear();
    any = false;
    return t;
  }
};

// Errors raised through the global handlers (paths without a TIFF handle) go to the collector
// of whichever call is active on this thread, or are dropped: never to stderr.
thread_local TiffErrors* t_active = nullptr;

int tiff_error_cb(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  if (auto* e = static_cast<TiffErrors*>(user)) e->add(module, fmt, ap);
  return 1;
}
int tiff_warning_cb(TIFF*, void*, const char*, const char*, va_list) { return 1; }
void tiff_global_error(const char* module, const char* fmt, va_list ap) {
  if (t_active) t_active->add(module, fmt, ap);
}
void tiff_global_warning(const char*, const char*, va_list) {}

void install_global_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    TIFFSetErrorHandler(tiff_global_error);
    TIFFSetWarningHandler(tiff_global_warning);
  });
}

struct ActiveScope {
  TiffErrors* prev;
  explicit ActiveScope(TiffErrors* e) : prev(t_active) { t_active = e; }
  ~ActiveScope() { t_active = prev; }
};

// max_alloc > 0 caps any single allocation libtiff makes for this file (bytes).
TIFF* open_with_handlers(const std::string& name, const char* mode, int fd, TiffErrors* errors,
                         std::int64_t max_alloc = 0) {
  install_global_handlers();
  ActiveScope scope(errors);
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  if (max_alloc > 0) TIFFOpenOptionsSetMaxSingleMemAlloc(opts, static_cast<tmsize_t>(max_alloc));
  TIFFOpenOptionsSetErrorHandlerExtR(opts, tiff_error_cb, errors);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, tiff_warning_cb, nullptr);
  TIFF* t =
      fd >= 0 ? TIFFFdOpenExt(fd, name.c_str(), mode, opts) : TIFFOpenExt(name.c_str(), mode, opts);
  TIFFOpenOptionsFree(opts);
  return t;
}

struct PageFormat {
  int width = 0, height = 0;
  PixelType type = PixelType::u8;
};

class TiffReader final : public SequenceReader {
 public:
  TiffReader(const std::string& path, std::int64_t max_pixels)
      : path_(path), max_pixels_(max_pixels) {
    check_ceiling(1, 1, max_pixels, "", path, -1);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw_os(path, "cannot open", errno);
    file_size_ = static_cast<std::uint64_t>(st.st_size);
    errors_.file = path;
    // "m": no memory-mapping, so a long file does not accumulate resident pages. libtiff's own
    // buffers (a strip, a tile, the offset arrays) are capped at two float frames of the ceiling.
    const std::int64_t cap = max_pixels > (std::int64_t{1} << 40) ? 0 : max_pixels * 8 + (1 << 20);
    tif_ = open_with_handlers(path, "rm", -1, &errors_, cap);
    if (!tif_) {
      if (::access(path.c_str(), R_OK) != 0) throw_os(path, "cannot open", errno);
      throw DataError("not a readable TIFF: " + errors_.take("unknown error"), {path});
    }
    try {  // the destructor does not run for a half-built reader
      ActiveScope scope(&errors_);
      const tdir_t n = TIFFNumberOfDirectories(tif_);
      if (errors_.any)
        throw DataError("corrupt page directory: " + errors_.take(""),
                        {path, static_cast<std::int64_t>(n)});
      const PageFormat f = page_format(0);
      info_ = {f.width, f.height, f.type, static_cast<std::int64_t>(n), "tiff"};
    } catch (...) {
      TIFFClose(tif_);
      throw;
    }
  }
  ~TiffReader() override {
    if (tif_) TIFFClose(tif_);
  }
  const SequenceInfo& info() const override { return info_; }

  bool next(AnyConstView& frame) override {
    if (index_ >= info_.frames) return false;
    ActiveScope scope(&errors_);
    if (index_ > 0 && !TIFFReadDirectory(tif_))
      throw DataError("cannot read the page directory: " + errors_.take("missing page"),
                      {path_, index_});
    const PageFormat f = page_format(index_);
    if (f.width != info_.width || f.height != info_.height || f.type != info_.type)
      throw DataError("page is " + shape_str(f.width, f.height, f.type) + ", the first page is " +
                          shape_str(info_.width, info_.height, info_.type),
                      {path_, index_});
    decode();
    frame = make_view(info_.type, buf_.data(), info_.width, info_.height);
    ++index_;
    return true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    throw DataError(what + (errors_.any ? ": " + errors_.take("") : std::string()),
                    {path_, index_});
  }

  PageFormat page_format(std::int64_t page) {
    std::uint32_t w = 0, h = 0;
    std::uint16_t bps = 1, spp = 1, fmt = SAMPLEFORMAT_UINT, photo = PHOTOMETRIC_MINISBLACK;
    if (!TIFFGetField(tif_, TIFFTAG_IMAGEWIDTH, &w) || !TIFFGetField(tif_, TIFFTAG_IMAGELENGTH, &h))
      throw DataError("page has no image size", {path_, page});
    TIFFGetFieldDefaulted(tif_, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetFieldDefaulted(tif_, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif_, TIFFTAG_SAMPLEFORMAT, &fmt);
    TIFFGetField(tif_, TIFFTAG_PHOTOMETRIC, &photo);
    if (!shape_ok(w, h))
      throw DataError("unsupported page size " + std::to_string(w) + "x" + std::to_string(h),
                      {path_, page});
    PageFormat f{static_cast<int>(w), static_cast<int>(h), PixelType::u8};
    const bool gray =
        spp == 1 && (photo == PHOTOMETRIC_MINISBLACK || photo == PHOTOMETRIC_MINISWHITE);
    if (gray && photo == PHOTOMETRIC_MINISWHITE)
      throw DataError("min-is-white photometric is not supported (only min-is-black gray)",
                      {path_, page});
    if (gray && fmt == SAMPLEFORMAT_UINT && bps == 8)
      f.type = PixelType::u8;
    else if (gray && fmt == SAMPLEFORMAT_UINT && bps == 16)
      f.type = PixelType::u16;
    else if (gray && fmt == SAMPLEFORMAT_IEEEFP && bps == 32)
      f.type = PixelType::f32;
    else
      throw DataError("unsupported TIFF pixel format: " + std::to_string(bps) + " bits, " +
                          std::to_string(spp) + " samples per pixel, sample format " +
                          std::to_string(fmt) + ", photometric " + std::to_string(photo) +
                          " (irnuc reads 8/16-bit unsigned and 32-bit float gray)",
                      {path_, page});
    check_bounds(f, w, h, page);
    return f;
  }

  // Refuses, before anything is allocated for it, a page larger than the frame-size ceiling,
  // uncompressed data larger than the file, or a tile out of proportion with the page.
  void check_bounds(const PageFormat& f, std::uint32_t w, std::uint32_t h, std::int64_t page) {
    check_ceiling(w, h, max_pixels_, "page", path_, page);
    const std::uint64_t bytes = std::uint64_t{w} * h * pixel_size(f.type);
    std::uint16_t comp = COMPRESSION_NONE;
    TIFFGetFieldDefaulted(tif_, TIFFTAG_COMPRESSION, &comp);
    if (comp == COMPRESSION_NONE && bytes > file_size_)
      throw DataError("uncompressed page of " + shape_str(f.width, f.height, f.type) + " needs " +
                          std::to_string(bytes) + " bytes but the file has only " +
                          std::to_string(file_size_),
                      {path_, page});
    if (!TIFFIsTiled(tif_)) return;
    std::uint32_t tw = 0, th = 0;
    TIFFGetField(tif_, TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(tif_, TIFFTAG_TILELENGTH, &th);
    // Tiles are multiples of 16 and may overhang the page, but not by more than the page itself.
    if (tw == 0 || th == 0 || tw > std::max<std::uint32_t>(2 * w, 256) ||
        th > std::max<std::uint32_t>(2 * h, 256))
      throw DataError("tile " + std::to_string(tw) + "x" + std::to_string(th) +
                          " is out of proportion with the page " + std::to_string(w) + "x" +
                          std::to_string(h) + " (at most twice each side, or 256)",
                      {path_, page});
    check_ceiling(tw, th, max_pixels_, "tile", path_, page);
  }

  void decode() {
    const std::size_t ps = pixel_size(info_.type);
    const std::size_t w = static_cast<std::size_t>(info_.width);
    const std::size_t h = static_cast<std::size_t>(info_.height);
    const std::size_t row_bytes = w * ps;
    buf_.resize(h * row_bytes);
    if (TIFFIsTiled(tif_)) {
      std::uint32_t tw = 0, th = 0;
      TIFFGetField(tif_, TIFFTAG_TILEWIDTH, &tw);
      TIFFGetField(tif_, TIFFTAG_TILELENGTH, &th);
      const tmsize_t tile_size = TIFFTileSize(tif_);
      if (tw == 0 || th == 0 || tile_size != static_cast<tmsize_t>(std::size_t{tw} * th * ps))
        fail("bad tile geometry");
      tile_.resize(static_cast<std::size_t>(tile_size));
      for (std::uint32_t ty = 0; ty < h; ty += th)
        for (std::uint32_t tx = 0; tx < w; tx += tw) {
          const ttile_t t = TIFFComputeTile(tif_, tx, ty, 0, 0);
          if (TIFFReadEncodedTile(tif_, t, tile_.data(), tile_size) != tile_size)
            fail("cannot read tile " + std::to_string(t));
          const std::size_t rows = std::min<std::size_t>(th, h - ty);
          const std::size_t cols = std::min<std::size_t>(tw, w - tx);
          for (std::size_t r = 0; r < rows; ++r)
            std::memcpy(buf_.data() + (ty + r) * row_bytes + tx * ps, tile_.data() + r * tw * ps,
                        cols * ps);
        }
      return;
    }
    std::uint32_t rps = 0;
    TIFFGetFieldDefaulted(tif_, TIFFTAG_ROWSPERSTRIP, &rps);
    rps = std::clamp<std::uint32_t>(rps, 1, static_cast<std::uint32_t>(h));
    const std::uint32_t strips = TIFFNumberOfStrips(tif_);
    if (static_cast<std::uint64_t>(strips) * rps < h) fail("too few strips for the image height");
    for (std::uint32_t s = 0; s * static_cast<std::uint64_t>(rps) < h; ++s) {
      const std::size_t y0 = static_cast<std::size_t>(s) * rps;
      const auto want = static_cast<tmsize_t>(std::min<std::size_t>(rps, h - y0) * row_bytes);
      if (TIFFReadEncodedStrip(tif_, s, buf_.data() + y0 * row_bytes, want) != want)
        fail("cannot read strip " + std::to_string(s));
    }
  }

  std::string path_;
  std::int64_t max_pixels_;
  std::uint64_t file_size_ = 0;
  TiffErrors errors_;  // before tif_: its address is registered with the handle
  TIFF* tif_ = nullptr;
  SequenceInfo info_;
  std::vector<unsigned char> buf_, tile_;
};

class TiffWriter final : public WriterBase {
 public:
  // libtiff wants samples in host order and swaps them itself for a big-endian file.
  TiffWriter(const std::string& path, int w, int h, PixelType t, bool big_endian,
             const DisplayStretch& display)
      : WriterBase(path, w, h, t, !kLittleHost),
        file_big_(big_endian),
        tmp_(TempPath::file(path, fd_)) {
    try {
      set_display(display);
    } catch (...) {
      ::close(fd_);
      throw;
    }
    errors_.file = tmp_.path();
    tif_ = open_with_handlers(tmp_.path(), big_endian ? "wb" : "wl", fd_, &errors_);
    if (!tif_) {
      ::close(fd_);
      throw IoError("cannot start TIFF: " + errors_.take("unknown error"), {path});
    }
  }
  ~TiffWriter() override {
    if (!committed_) abandon();
  }

 protected:
  void put_frame(const unsigned char* bytes, std::int64_t index) override {
    ActiveScope scope(&errors_);
    const std::size_t ps = pixel_size(type_);
    const std::size_t row_bytes = static_cast<std::size_t>(width_) * ps;
    const auto rps = static_cast<std::uint32_t>(
        std::clamp<std::size_t>((64 << 10) / row_bytes, 1, static_cast<std::size_t>(height_)));
    TIFFSetField(tif_, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
    TIFFSetField(tif_, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(width_));
    TIFFSetField(tif_, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(height_));
    TIFFSetField(tif_, TIFFTAG_BITSPERSAMPLE, static_cast<std::uint16_t>(ps * 8));
    TIFFSetField(tif_, TIFFTAG_SAMPLESPERPIXEL, static_cast<std::uint16_t>(1));
    TIFFSetField(tif_, TIFFTAG_SAMPLEFORMAT,
                 type_ == PixelType::f32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
    TIFFSetField(tif_, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif_, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif_, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
    TIFFSetField(tif_, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT);
    TIFFSetField(tif_, TIFFTAG_ROWSPERSTRIP, rps);
    // libtiff byte-swaps the strip buffer in place for a foreign-order file: never hand it the
    // caller's frame then.
    const bool swab = ps > 1 && file_big_ == kLittleHost;
    for (std::uint32_t s = 0; s * static_cast<std::size_t>(rps) < static_cast<std::size_t>(height_);
         ++s) {
      const std::size_t y0 = static_cast<std::size_t>(s) * rps;
      const std::size_t n = std::min<std::size_t>(rps, height_ - y0) * row_bytes;
      void* src = const_cast<unsigned char*>(bytes + y0 * row_bytes);
      if (swab) {
        strip_.assign(bytes + y0 * row_bytes, bytes + y0 * row_bytes + n);
        src = strip_.data();
      }
      errno = 0;
      if (TIFFWriteEncodedStrip(tif_, s, src, static_cast<tmsize_t>(n)) < 0)
        throw IoError("cannot write TIFF strip: " + errors_.take_os("write failed"),
                      {path_, index});
    }
    errno = 0;
    if (!TIFFWriteDirectory(tif_))
      throw IoError("cannot write TIFF page: " + errors_.take_os("write failed"), {path_, index});
  }

  void finish(std::int64_t frames) override {
    if (frames == 0) throw InvalidArgument("a TIFF needs at least one frame", {path_});
    ActiveScope scope(&errors_);
    errno = 0;
    const int ok = TIFFFlush(tif_);
    TIFFClose(tif_);  // also closes the descriptor
    tif_ = nullptr;
    if (!ok || errors_.any)
      throw IoError("cannot finish TIFF: " + errors_.take_os("flush failed"), {path_});
    tmp_.commit();
  }

  void abandon() noexcept override {
    if (tif_) {
      ActiveScope scope(&errors_);
      TIFFClose(tif_);
    }
    tif_ = nullptr;
    tmp_.discard();
  }

 private:
  bool file_big_;
  int fd_ = -1;
  TempPath tmp_;
  TiffErrors errors_;
  TIFF* tif_ = nullptr;
  std::vector<unsigned char> strip_;
};

}  // namespace

std::unique_ptr<SequenceReader> open_tiff(const std::string& path, std::int64_t max_pixels) {
  return std::make_unique<TiffReader>(path, max_pixels);
}

std::unique_ptr<SequenceWriter> create_tiff(const std::string& path, int w, int h, PixelType t,
                                            bool big_endian, const DisplayStretch& display) {
  return std::make_unique<TiffWriter>(path, w, h, t, big_endian, display);
}

}  // namespace irnuc::io_detail
