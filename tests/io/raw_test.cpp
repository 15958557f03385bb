// SPDX-License-Identifier: Apache-2.0
// Headerless raw sequences: round trips, byte order, headers, truncation, streams and memory.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <thread>

#include "io_test_util.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 13, H = 7, N = 3;

template <class T>
void raw_round_trip(bool big) {
  const std::string dir = scratch();
  const std::string path = dir + "/seq.raw";
  RawHints hints{W, H, pixel_type_of<T>(), big, 0, 0};
  write_pattern<T>(path, W, H, N, hints);
  const auto bytes = read_bytes(path);
  ASSERT_EQ(bytes.size(), std::size_t{N} * W * H * sizeof(T));
  // The first sample in the requested byte order.
  std::vector<unsigned char> first;
  put(first, sample_bits(pattern_value<T>(0, 0, 0)), sizeof(T), big);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), bytes.begin()));
  expect_pattern<T>(path, W, H, N, hints, "raw");
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"seq.raw"});  // no temporaries left
}

long rss_pages() {
  long size = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &size, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident;
}

}  // namespace

TEST(Raw, RoundTripEveryTypeLittleEndian) {
  raw_round_trip<std::uint8_t>(false);
  raw_round_trip<std::uint16_t>(false);
  raw_round_trip<float>(false);
}

TEST(Raw, RoundTripEveryTypeBigEndian) {
  raw_round_trip<std::uint8_t>(true);
  raw_round_trip<std::uint16_t>(true);
  raw_round_trip<float>(true);
}

TEST(Raw, FileAndFrameHeadersAreSkipped) {
  const std::string dir = scratch();
  for (bool big : {false, true}) {
    // Headers full of non-zero bytes, as a camera dump would have.
    std::vector<unsigned char> d(10, 0xAB);
    for (int k = 0; k < N; ++k) {
      d.insert(d.end(), 6, static_cast<unsigned char>(0xC0 + k));
      for (std::uint16_t s : pattern<std::uint16_t>(W, H, k)) put(d, s, 2, big);
    }
    const std::string path = dir + (big ? "/be.dat" : "/le.dat");
    write_bytes(path, d);
    expect_pattern<std::uint16_t>(path, W, H, N, RawHints{W, H, PixelType::u16, big, 10, 6});
  }
}

TEST(Raw, OddHeaderSizesStillGiveAlignedFrames) {
  // A 3-byte file header and 1-byte frame headers misalign every u16 sample in the file.
  const std::string path = scratch() + "/odd.bin";
  std::vector<unsigned char> d(3, 0x11);
  for (int k = 0; k < N; ++k) {
    d.push_back(0x22);
    for (std::uint16_t s : pattern<std::uint16_t>(W, H, k)) put(d, s, 2, false);
  }
  write_bytes(path, d);
  auto in = open_sequence(path, RawHints{W, H, PixelType::u16, false, 3, 1});
  AnyConstView f;
  for (int k = 0; k < N; ++k) {
    ASSERT_TRUE(in->next(f));
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(f.data) % 2, 0u);
    EXPECT_EQ(frame_values<std::uint16_t>(f), pattern<std::uint16_t>(W, H, k));
  }
}

TEST(Raw, WriterEmitsZeroHeadersThatReadBack) {
  const std::string path = scratch() + "/hdr.raw";
  const RawHints hints{W, H, PixelType::f32, false, 16, 4};
  write_pattern<float>(path, W, H, N, hints);
  const auto bytes = read_bytes(path);
  ASSERT_EQ(bytes.size(), 16 + std::size_t{N} * (4 + W * H * 4));
  for (int i = 0; i < 20; ++i) EXPECT_EQ(bytes[static_cast<std::size_t>(i)], 0) << i;
  expect_pattern<float>(path, W, H, N, hints);
}

TEST(Raw, TruncatedFileNamesFileFrameAndByteCounts) {
  const std::string path = scratch() + "/short.u16";
  std::vector<unsigned char> d;
  for (int k = 0; k < N; ++k)
    for (std::uint16_t s : pattern<std::uint16_t>(W, H, k)) put(d, s, 2, false);
  d.resize(d.size() - 10);
  write_bytes(path, d);
  const RawHints hints{W, H, PixelType::u16};
  expect_error<DataError>([&] { open_sequence(path, hints); },
                          {path, "frame 2", "truncated", "expected 182 bytes", "got 172"});
  try {
    open_sequence(path, hints);
  } catch (const DataError& e) {
    EXPECT_EQ(e.context().path, path);
    EXPECT_EQ(e.context().frame, 2);
  }
  // With a frame header the counts include it.
  expect_error<DataError>(
      [&] {
        open_sequence(path, RawHints{W, H, PixelType::u16, false, 0, 32});
      },
      {path, "frame 2", "expected 214 bytes", "got 108"});
}

TEST(Raw, FileShorterThanItsHeaderIsRejected) {
  const std::string path = scratch() + "/tiny.raw";
  write_bytes(path, std::vector<unsigned char>(5, 0));
  expect_error<DataError>(
      [&] {
        open_sequence(path, RawHints{W, H, PixelType::u8, false, 64, 0});
      },
      {path, "64-byte file header"});
}

TEST(Raw, NeedsWidthAndHeight) {
  const std::string path = scratch() + "/x.raw";
  write_bytes(path, std::vector<unsigned char>(182, 0));
  expect_error<InvalidArgument>([&] { open_sequence(path); }, {path, "width and height"});
  expect_error<InvalidArgument>([&] { open_sequence(path, RawHints{W, 0}); }, {path});
  expect_error<InvalidArgument>([&] { open_sequence("-"); }, {"-", "width and height"});
  expect_error<IoError>(
      [&] {
        open_sequence(path + ".missing", RawHints{W, H});
      },
      {path + ".missing", "No such file"});
}

TEST(Raw, NativeFramesAreViewsIntoOneMapping) {
  // 2000 frames: the reader must neither copy nor accumulate; frames sit one frame-size apart
  // in a single mapping and the resident set does not grow with the sequence.
  const std::string path = scratch() + "/long.raw";
  constexpr int w = 96, h = 80, n = 2000;
  {
    std::vector<std::uint16_t> f(static_cast<std::size_t>(w) * h);
    std::FILE* out = std::fopen(path.c_str(), "wb");
    ASSERT_NE(out, nullptr);
    for (int k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < f.size(); ++i) f[i] = static_cast<std::uint16_t>(k + i);
      std::fwrite(f.data(), 2, f.size(), out);
    }
    std::fclose(out);
  }
  auto in = open_sequence(path, RawHints{w, h, PixelType::u16});
  ASSERT_EQ(in->info().frames, n);
  AnyConstView f;
  ASSERT_TRUE(in->next(f));
  const auto* base = static_cast<const unsigned char*>(f.data);
  const long rss0 = rss_pages();
  bool values_ok = true, layout_ok = true;
  for (int k = 1; k < n; ++k) {
    ASSERT_TRUE(in->next(f));
    const auto* p = static_cast<const unsigned char*>(f.data);
    layout_ok = layout_ok && p == base + static_cast<std::size_t>(k) * w * h * 2;
    const auto v = f.as<std::uint16_t>();
    values_ok = values_ok && v(0, 0) == static_cast<std::uint16_t>(k) &&
                v(w - 1, h - 1) == static_cast<std::uint16_t>(k + w * h - 1);
  }
  EXPECT_TRUE(layout_ok);
  EXPECT_TRUE(values_ok);
  EXPECT_FALSE(in->next(f));
  const long grown_kib = (rss_pages() - rss0) * (::sysconf(_SC_PAGESIZE) / 1024);
  EXPECT_LT(grown_kib, 8 * 1024) << "resident set grew by " << grown_kib << " KiB over a "
                                 << (n * w * h * 2 >> 20) << " MiB file";
}

TEST(Raw, SwappedFramesReuseOneBuffer) {
  const std::string path = scratch() + "/long_be.raw";
  constexpr int n = 2000;
  std::vector<unsigned char> d;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < W * H; ++i) put(d, static_cast<std::uint64_t>(k * 3 + i), 2, true);
  write_bytes(path, d);
  auto in = open_sequence(path, RawHints{W, H, PixelType::u16, true});
  AnyConstView f;
  ASSERT_TRUE(in->next(f));
  const void* buf = f.data;
  bool same = true, values_ok = true;
  for (int k = 1; k < n; ++k) {
    ASSERT_TRUE(in->next(f));
    same = same && f.data == buf;
    values_ok = values_ok && f.as<std::uint16_t>()(1, 0) == k * 3 + 1;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(values_ok);
}

TEST(Raw, ZeroLengthFileIsAnEmptySequence) {
  const std::string path = scratch() + "/empty.raw";
  write_bytes(path, {});
  auto in = open_sequence(path, RawHints{W, H});
  EXPECT_EQ(in->info().frames, 0);
  AnyConstView f;
  EXPECT_FALSE(in->next(f));
}

TEST(RawStream, PipeFromShell) {
  const std::string dir = scratch();
  const std::string path = dir + "/seq.raw";
  const RawHints hints{W, H, PixelType::u16, true, 8, 2};
  write_pattern<std::uint16_t>(path, W, H, N, hints);
  // Through a real pipe, in small writes, so reads come back short.
  std::FILE* p = ::popen(("dd if='" + path + "' bs=37 2>/dev/null").c_str(), "r");
  ASSERT_NE(p, nullptr);
  auto in = open_raw_stream(p, hints, "pipe");
  EXPECT_EQ(in->info().frames, -1);
  EXPECT_EQ(in->info().format, "stream");
  AnyConstView f;
  for (int k = 0; k < N; ++k) {
    ASSERT_TRUE(in->next(f));
    EXPECT_EQ(frame_values<std::uint16_t>(f), pattern<std::uint16_t>(W, H, k));
  }
  EXPECT_FALSE(in->next(f));
  EXPECT_EQ(in->index(), N);
  in.reset();
  EXPECT_EQ(::pclose(p), 0);
}

TEST(RawStream, TruncatedStreamNamesFrame) {
  std::FILE* t = std::tmpfile();
  ASSERT_NE(t, nullptr);
  std::vector<unsigned char> d(2 * 91 + 50, 7);
  std::fwrite(d.data(), 1, d.size(), t);
  std::rewind(t);
  auto in = open_raw_stream(t, RawHints{W, H, PixelType::u8}, "cam");
  AnyConstView f;
  EXPECT_TRUE(in->next(f));
  EXPECT_TRUE(in->next(f));
  expect_error<DataError>([&] { in->next(f); }, {"cam", "frame 2", "expected 91 bytes", "got 50"});
  std::fclose(t);
}

TEST(RawStream, StdinAndStdoutDash) {
  const std::string dir = scratch();
  const std::string out_path = dir + "/stdout.bin";
  const RawHints hints{W, H, PixelType::f32, false, 0, 4};
  // Redirect fd 1 into a file while the "-" writer runs; no assertions until it is restored.
  std::fflush(stdout);
  const int saved_out = ::dup(1);
  const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ::dup2(fd, 1);
  ::close(fd);
  std::string error;
  try {
    write_pattern<float>("-", W, H, N, hints);
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::fflush(stdout);
  ::dup2(saved_out, 1);
  ::close(saved_out);
  ASSERT_EQ(error, "");
  EXPECT_EQ(read_bytes(out_path).size(), std::size_t{N} * (4 + W * H * 4));
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"stdout.bin"});

  const int saved_in = ::dup(0);
  const int in_fd = ::open(out_path.c_str(), O_RDONLY);
  ASSERT_GE(in_fd, 0);
  ::dup2(in_fd, 0);
  ::close(in_fd);
  std::clearerr(stdin);
  std::vector<std::vector<float>> got;
  std::string format;
  try {
    auto in = open_sequence("-", hints);
    format = in->info().format;
    AnyConstView f;
    while (in->next(f)) got.push_back(frame_values<float>(f));
  } catch (const std::exception& e) {
    error = e.what();
  }
  ::dup2(saved_in, 0);
  ::close(saved_in);
  std::clearerr(stdin);
  ASSERT_EQ(error, "");
  EXPECT_EQ(format, "stdin");
  ASSERT_EQ(got.size(), std::size_t{N});
  for (int k = 0; k < N; ++k) EXPECT_EQ(got[static_cast<std::size_t>(k)], pattern<float>(W, H, k));
}

TEST(RawStream, NamedPipeIsReadAsAStream) {
  const std::string path = scratch() + "/fifo.raw";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  std::thread feeder([&] {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return;
    for (int k = 0; k < N; ++k) {
      const auto v = pattern<std::uint8_t>(W, H, k);
      std::fwrite(v.data(), 1, v.size(), f);
    }
    std::fclose(f);
  });
  auto in = open_sequence(path, RawHints{W, H, PixelType::u8});
  EXPECT_EQ(in->info().frames, -1);
  AnyConstView f;
  int k = 0;
  while (in->next(f)) {
    EXPECT_EQ(frame_values<std::uint8_t>(f), pattern<std::uint8_t>(W, H, k));
    ++k;
  }
  feeder.join();
  EXPECT_EQ(k, N);
}
