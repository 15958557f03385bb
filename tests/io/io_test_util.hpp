// SPDX-License-Identifier: Apache-2.0
// Helpers for the io tests: scratch folders, pattern frames, byte-level files and minimal
// independent TIFF/PNG encoders, so the readers are not only checked against our own writers.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

// IRNUC_TEST_ASAN: built with AddressSanitizer (gcc or clang), which reserves terabytes of
// shadow memory, so a test cannot cap a child's address space (RLIMIT_AS) there.
#if defined(__SANITIZE_ADDRESS__)
#define IRNUC_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IRNUC_TEST_ASAN 1
#endif
#endif

#include "irnuc/error.hpp"
#include "irnuc/frame.hpp"
#include "irnuc/io.hpp"

namespace iotest {

namespace fs = std::filesystem;

/// A fresh, empty folder for the running test.
inline std::string scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  const fs::path p = fs::path(IRNUC_TEST_TMP) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

inline std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

inline std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::vector<unsigned char>& d) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(d.data()), static_cast<std::streamsize>(d.size()));
}

inline void append(std::vector<unsigned char>& out, const std::string& s) {
  out.insert(out.end(), s.begin(), s.end());
}

/// Appends `size` bytes of v in the given byte order.
inline void put(std::vector<unsigned char>& out, std::uint64_t v, int size, bool big) {
  for (int i = 0; i < size; ++i) {
    const int shift = 8 * (big ? size - 1 - i : i);
    out.push_back(static_cast<unsigned char>(v >> shift));
  }
}

inline std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

/// Sample values that differ per pixel and per frame and reach the ends of the type's range.
template <class T>
T pattern_value(int x, int y, int k) {
  if constexpr (std::is_same_v<T, std::uint8_t>)
    return static_cast<T>((x * 7 + y * 31 + k * 53 + (x == 0 && y == 0 ? 255 : 0)) % 256);
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return static_cast<T>((x * 1031 + y * 7919 + k * 4099 + 300 + (x == 1 && y == 0 ? 65235 : 0)) %
                          65536);
  else
    return static_cast<float>(x) * 0.5f - static_cast<float>(y) * 1.25f +
           100.75f * static_cast<float>(k) + 0.1f;
}

template <class T>
std::vector<T> pattern(int w, int h, int k) {
  std::vector<T> v(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v[static_cast<std::size_t>(y) * w + x] = pattern_value<T>(x, y, k);
  return v;
}

template <class T>
irnuc::ConstView<T> view_of(const std::vector<T>& v, int w, int h) {
  return irnuc::ConstView<T>(v.data(), w, h);
}

/// Copies a contiguous frame of `t` into a vector<T> (checks the type).
template <class T>
std::vector<T> frame_values(const irnuc::AnyConstView& f) {
  EXPECT_EQ(f.type, irnuc::pixel_type_of<T>());
  std::vector<T> v;
  if (f.type != irnuc::pixel_type_of<T>()) return v;
  const auto c = f.as<T>();
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) v.push_back(c(x, y));
  return v;
}

/// The bits of one sample as an integer (a float's IEEE-754 pattern), for put().
template <class T>
std::uint64_t sample_bits(T s) {
  if constexpr (std::is_same_v<T, float>)
    return float_bits(s);
  else
    return s;
}

/// Samples as little-endian bytes (the input format of the encoders below).
template <class T>
std::vector<unsigned char> le_bytes(const std::vector<T>& v) {
  std::vector<unsigned char> out;
  for (T s : v) put(out, sample_bits(s), sizeof(T), false);
  return out;
}

// ---- a minimal classic-TIFF encoder: uncompressed, gray, strips or tiles ----

struct TiffPage {
  int width = 0, height = 0;
  int bits = 16;                    // bits per sample
  int sample_format = 1;            // 1 unsigned, 2 signed, 3 float
  int samples = 1;                  // samples per pixel
  int photometric = 1;              // 1 min-is-black, 2 RGB
  std::vector<unsigned char> data;  // little-endian samples, rows contiguous
  int rows_per_strip = 0;           // 0: one strip
  int tile = 0;                     // tile width = length (multiple of 16); 0: strips
  bool packbits = false;            // PackBits-compress each strip row (strips only)
};

/// PackBits with literal runs only: a valid (if unhelpful) encoding of one row.
inline std::vector<unsigned char> packbits_row(const unsigned char* row, std::size_t n) {
  std::vector<unsigned char> out;
  for (std::size_t i = 0; i < n; i += 128) {
    const std::size_t k = std::min<std::size_t>(128, n - i);
    out.push_back(static_cast<unsigned char>(k - 1));
    out.insert(out.end(), row + i, row + i + k);
  }
  return out;
}

/// Layout per page: IFD, its out-of-line arrays, then the page's data; `data_last` instead puts
/// all pixel data after every IFD (so a truncated tail cuts pixels, not directories).
inline std::vector<unsigned char> make_tiff(const std::vector<TiffPage>& pages, bool big,
                                            bool data_last = false) {
  std::vector<unsigned char> out;
  append(out, big ? "MM" : "II");
  put(out, 42, 2, big);
  put(out, 8, 4, big);
  struct Entry {
    int tag, type;
    std::vector<std::uint32_t> values;
  };
  // Chunks (strips or tiles) in file byte order, per page.
  std::vector<std::vector<std::vector<unsigned char>>> chunks(pages.size());
  for (std::size_t p = 0; p < pages.size(); ++p) {
    const TiffPage& pg = pages[p];
    const int bps = pg.bits / 8 * pg.samples;
    auto sample_bytes = [&](int x, int y, std::vector<unsigned char>& dst) {
      const std::size_t at = (static_cast<std::size_t>(y) * pg.width + x) * bps;
      for (int s = 0; s < pg.samples; ++s) {
        const int sb = pg.bits / 8;
        const unsigned char* src = pg.data.data() + at + s * sb;
        for (int b = 0; b < sb; ++b) dst.push_back(big ? src[sb - 1 - b] : src[b]);
      }
    };
    if (pg.tile) {
      for (int ty = 0; ty < pg.height; ty += pg.tile)
        for (int tx = 0; tx < pg.width; tx += pg.tile) {
          std::vector<unsigned char> c;
          for (int y = ty; y < ty + pg.tile; ++y)
            for (int x = tx; x < tx + pg.tile; ++x) {
              if (x < pg.width && y < pg.height)
                sample_bytes(x, y, c);
              else
                c.insert(c.end(), static_cast<std::size_t>(bps), 0);
            }
          chunks[p].push_back(std::move(c));
        }
    } else {
      const int rps = pg.rows_per_strip ? pg.rows_per_strip : pg.height;
      for (int y0 = 0; y0 < pg.height; y0 += rps) {
        std::vector<unsigned char> c;
        for (int y = y0; y < std::min(pg.height, y0 + rps); ++y) {
          std::vector<unsigned char> row;
          for (int x = 0; x < pg.width; ++x) sample_bytes(x, y, row);
          if (pg.packbits) row = packbits_row(row.data(), row.size());
          c.insert(c.end(), row.begin(), row.end());
        }
        chunks[p].push_back(std::move(c));
      }
    }
  }
  auto entries_of = [&](std::size_t p, const std::vector<std::uint32_t>& offsets) {
    const TiffPage& pg = pages[p];
    std::vector<std::uint32_t> counts;
    for (const auto& c : chunks[p]) counts.push_back(static_cast<std::uint32_t>(c.size()));
    std::vector<Entry> e = {
        {256, 4, {static_cast<std::uint32_t>(pg.width)}},
        {257, 4, {static_cast<std::uint32_t>(pg.height)}},
        {258, 3, std::vector<std::uint32_t>(static_cast<std::size_t>(pg.samples), pg.bits)},
        {259, 3, {pg.packbits ? 32773u : 1u}},
        {262, 3, {static_cast<std::uint32_t>(pg.photometric)}},
        {277, 3, {static_cast<std::uint32_t>(pg.samples)}},
        {284, 3, {1}},
        {339, 3,
         std::vector<std::uint32_t>(static_cast<std::size_t>(pg.samples), pg.sample_format)},
    };
    if (pg.tile) {
      e.push_back({322, 4, {static_cast<std::uint32_t>(pg.tile)}});
      e.push_back({323, 4, {static_cast<std::uint32_t>(pg.tile)}});
      e.push_back({324, 4, offsets});
      e.push_back({325, 4, counts});
    } else {
      e.push_back({273, 4, offsets});
      e.push_back(
          {278,
           4,
           {static_cast<std::uint32_t>(pg.rows_per_strip ? pg.rows_per_strip : pg.height)}});
      e.push_back({279, 4, counts});
    }
    std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.tag < b.tag; });
    return e;
  };
  auto ifd_size = [&](const std::vector<Entry>& e) {
    std::size_t n = 2 + 12 * e.size() + 4;
    for (const auto& en : e) {
      const std::size_t bytes = en.values.size() * (en.type == 3 ? 2 : 4);
      if (bytes > 4) n += bytes;
    }
    return n;
  };
  // Pass 1: sizes, to know where every IFD and chunk lands.
  std::vector<std::size_t> ifd_at(pages.size()), data_at(pages.size());
  std::size_t pos = 8;
  for (std::size_t p = 0; p < pages.size(); ++p) {
    const auto e = entries_of(p, std::vector<std::uint32_t>(chunks[p].size(), 0));
    ifd_at[p] = pos;
    pos += ifd_size(e);
    if (!data_last) {
      data_at[p] = pos;
      for (const auto& c : chunks[p]) pos += c.size();
    }
  }
  if (data_last)
    for (std::size_t p = 0; p < pages.size(); ++p) {
      data_at[p] = pos;
      for (const auto& c : chunks[p]) pos += c.size();
    }
  // Pass 2: emit.
  auto emit_data = [&](std::size_t p) {
    for (const auto& c : chunks[p]) out.insert(out.end(), c.begin(), c.end());
  };
  for (std::size_t p = 0; p < pages.size(); ++p) {
    std::vector<std::uint32_t> offsets;
    std::size_t at = data_at[p];
    for (const auto& c : chunks[p]) {
      offsets.push_back(static_cast<std::uint32_t>(at));
      at += c.size();
    }
    const auto e = entries_of(p, offsets);
    std::size_t extra = ifd_at[p] + 2 + 12 * e.size() + 4;
    std::vector<unsigned char> tail;
    put(out, e.size(), 2, big);
    for (const auto& en : e) {
      const int sz = en.type == 3 ? 2 : 4;
      put(out, static_cast<std::uint64_t>(en.tag), 2, big);
      put(out, static_cast<std::uint64_t>(en.type), 2, big);
      put(out, en.values.size(), 4, big);
      if (en.values.size() * static_cast<std::size_t>(sz) <= 4) {
        std::vector<unsigned char> field;
        for (auto v : en.values) put(field, v, sz, big);
        field.resize(4, 0);
        out.insert(out.end(), field.begin(), field.end());
      } else {
        put(out, extra, 4, big);
        for (auto v : en.values) put(tail, v, sz, big);
        extra += en.values.size() * static_cast<std::size_t>(sz);
      }
    }
    put(out, p + 1 < pages.size() ? ifd_at[p + 1] : 0, 4, big);
    out.insert(out.end(), tail.begin(), tail.end());
    if (!data_last) emit_data(p);
  }
  if (data_last)
    for (std::size_t p = 0; p < pages.size(); ++p) emit_data(p);
  return out;
}

// ---- a minimal PNG encoder: zlib "stored" blocks, filter 0 ----

inline std::uint32_t crc32(const unsigned char* d, std::size_t n, std::uint32_t crc = 0) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= d[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline void png_chunk(std::vector<unsigned char>& out, const char* type,
                      const std::vector<unsigned char>& data) {
  put(out, data.size(), 4, true);
  std::vector<unsigned char> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out.insert(out.end(), body.begin(), body.end());
  put(out, crc32(body.data(), body.size()), 4, true);
}

/// `samples`: w·h·channels values (palette indices for colour type 3), `depth` 8 or 16.
inline std::vector<unsigned char> make_png(int w, int h, int color_type, int depth,
                                           const std::vector<std::uint16_t>& samples,
                                           const std::vector<unsigned char>& plte = {},
                                           const std::vector<unsigned char>& trns = {},
                                           bool adam7 = false) {
  const int channels = color_type == 0   ? 1
                       : color_type == 2 ? 3
                       : color_type == 3 ? 1
                       : color_type == 4 ? 2
                                         : 4;
  std::vector<unsigned char> raw;
  auto emit = [&](int x0, int y0, int dx, int dy) {
    if (x0 >= w || y0 >= h) return;  // empty passes have no rows at all
    for (int y = y0; y < h; y += dy) {
      raw.push_back(0);
      for (int x = x0; x < w; x += dx)
        for (int c = 0; c < channels; ++c)
          put(raw, samples[(static_cast<std::size_t>(y) * w + x) * channels + c], depth / 8, true);
    }
  };
  if (adam7) {
    const int pass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                            {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
    for (const auto& ps : pass) emit(ps[0], ps[1], ps[2], ps[3]);
  } else {
    emit(0, 0, 1, 1);
  }
  std::vector<unsigned char> z = {0x78, 0x01};
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    z.push_back(pos + n == raw.size() ? 1 : 0);
    put(z, n, 2, false);
    put(z, ~n & 0xffff, 2, false);
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(pos),
             raw.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put(z, (b << 16) | a, 4, true);

  std::vector<unsigned char> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<unsigned char> ihdr;
  put(ihdr, static_cast<std::uint64_t>(w), 4, true);
  put(ihdr, static_cast<std::uint64_t>(h), 4, true);
  ihdr.push_back(static_cast<unsigned char>(depth));
  ihdr.push_back(static_cast<unsigned char>(color_type));
  ihdr.insert(ihdr.end(), {0, 0, static_cast<unsigned char>(adam7 ? 1 : 0)});
  png_chunk(out, "IHDR", ihdr);
  if (!plte.empty()) png_chunk(out, "PLTE", plte);
  if (!trns.empty()) png_chunk(out, "tRNS", trns);
  // Two IDAT chunks, to exercise chunk boundaries inside the stream.
  const std::size_t half = z.size() / 2;
  png_chunk(out, "IDAT",
            std::vector<unsigned char>(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(half)));
  png_chunk(out, "IDAT",
            std::vector<unsigned char>(z.begin() + static_cast<std::ptrdiff_t>(half), z.end()));
  png_chunk(out, "IEND", {});
  return out;
}

/// Writes `frames` pattern frames of T through create_sequence and commits.
template <class T>
void write_pattern(const std::string& path, int w, int h, int frames,
                   const irnuc::RawHints& hints = {}) {
  auto out = irnuc::create_sequence(path, w, h, irnuc::pixel_type_of<T>(), hints);
  for (int k = 0; k < frames; ++k) {
    const auto v = pattern<T>(w, h, k);
    out->write(view_of(v, w, h));
  }
  out->commit();
}

/// Reads `path` back and expects exactly the pattern frames, then the end (twice).
template <class T>
void expect_pattern(const std::string& path, int w, int h, int frames,
                    const irnuc::RawHints& hints = {}, const std::string& format = "") {
  auto in = irnuc::open_sequence(path, hints);
  EXPECT_EQ(in->info().width, w);
  EXPECT_EQ(in->info().height, h);
  EXPECT_EQ(in->info().type, irnuc::pixel_type_of<T>());
  if (in->info().frames != -1) {
    EXPECT_EQ(in->info().frames, frames);
  }
  if (!format.empty()) {
    EXPECT_EQ(in->info().format, format);
  }
  irnuc::AnyConstView f;
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(in->next(f)) << path << " ended at frame " << k;
    EXPECT_EQ(f.width, w);
    EXPECT_EQ(f.height, h);
    EXPECT_EQ(frame_values<T>(f), pattern<T>(w, h, k)) << path << " frame " << k;
    EXPECT_EQ(in->index(), k + 1);
  }
  EXPECT_FALSE(in->next(f));
  EXPECT_FALSE(in->next(f));
  EXPECT_EQ(in->index(), frames);
}

/// Runs fn with fd 2 sent to a file; returns what was written there.
template <class Fn>
inline std::string capture_stderr(const std::string& file, Fn&& fn) {
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, 2);
  ::close(fd);
  fn();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  const auto b = read_bytes(file);
  return std::string(b.begin(), b.end());
}

/// Whether the shared real-data folder is present.
inline std::string shared_data() {
  const std::string p = IRNUC_SHARED_DATA;
  return fs::is_directory(p) ? p : std::string();
}

/// Expects `fn` to throw E whose message contains every one of `parts`.
template <class E, class Fn>
void expect_error(Fn&& fn, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one mentioning " << parts.front();
  } catch (const E& e) {
    if constexpr (std::is_same_v<E, irnuc::DataError>) {
      EXPECT_EQ(dynamic_cast<const irnuc::IoError*>(&e), nullptr) << "an IoError: " << e.what();
    }
    const std::string m = e.what();
    for (const auto& p : parts)
      EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

}  // namespace iotest
