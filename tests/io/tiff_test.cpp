// SPDX-License-Identifier: Apache-2.0
// Multi-page TIFF: round trips, hand-built strip/tile files of both byte orders, rejections.
#include "io_test_util.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 13, H = 7, N = 3;

template <class T>
void tiff_round_trip(bool big) {
  const std::string dir = scratch();
  const std::string path = dir + "/seq.tif";
  write_pattern<T>(path, W, H, N, RawHints{0, 0, PixelType::u8, big});
  const auto b = read_bytes(path);
  ASSERT_GE(b.size(), 8u);
  EXPECT_EQ(b[0], big ? 'M' : 'I');
  expect_pattern<T>(path, W, H, N, {}, "tiff");
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"seq.tif"});
}

template <class T>
TiffPage page_of(int w, int h, int k) {
  TiffPage p;
  p.width = w;
  p.height = h;
  p.bits = 8 * sizeof(T);
  p.sample_format = std::is_same_v<T, float> ? 3 : 1;
  p.data = le_bytes(pattern<T>(w, h, k));
  return p;
}

// Reads every frame of path; a DataError's message goes to err. Returns what landed on stderr.
std::string read_all_capturing(const std::string& dir, const std::string& path, std::string& err) {
  return capture_stderr(dir + "/stderr.txt", [&] {
    try {
      auto in = open_sequence(path);
      AnyConstView f;
      while (in->next(f)) {
      }
    } catch (const DataError& e) {
      err = e.what();
    }
  });
}

}  // namespace

TEST(Tiff, RoundTripEveryTypeLittleEndian) {
  tiff_round_trip<std::uint8_t>(false);
  tiff_round_trip<std::uint16_t>(false);
  tiff_round_trip<float>(false);
}

TEST(Tiff, RoundTripEveryTypeBigEndian) {
  tiff_round_trip<std::uint8_t>(true);
  tiff_round_trip<std::uint16_t>(true);
  tiff_round_trip<float>(true);
}

TEST(Tiff, RoundTripLargeFrameSpansManyStrips) {
  // 700x300 u16 is 420 KB a page: several 64 KiB strips per page.
  const std::string path = scratch() + "/big.tiff";
  write_pattern<std::uint16_t>(path, 700, 300, 2);
  expect_pattern<std::uint16_t>(path, 700, 300, 2);
}

TEST(Tiff, ReadsHandMadeStripsOfBothByteOrders) {
  const std::string dir = scratch();
  for (bool big : {false, true}) {
    std::vector<TiffPage> pages;
    for (int k = 0; k < N; ++k) {
      pages.push_back(page_of<std::uint16_t>(W, H, k));
      pages.back().rows_per_strip = 3;  // strips of 3, 3 and 1 rows
    }
    const std::string path = dir + (big ? "/be.tif" : "/le.tif");
    write_bytes(path, make_tiff(pages, big));
    expect_pattern<std::uint16_t>(path, W, H, N);
  }
  std::vector<TiffPage> f32, u8;
  for (int k = 0; k < N; ++k) {
    f32.push_back(page_of<float>(W, H, k));
    u8.push_back(page_of<std::uint8_t>(W, H, k));
  }
  write_bytes(dir + "/f32.tif", make_tiff(f32, true));
  expect_pattern<float>(dir + "/f32.tif", W, H, N);
  write_bytes(dir + "/u8.tif", make_tiff(u8, false));
  expect_pattern<std::uint8_t>(dir + "/u8.tif", W, H, N);
}

TEST(Tiff, ReadsPackBitsStripsIntoOneReusedBuffer) {
  const std::string path = scratch() + "/pb.tif";
  std::vector<TiffPage> pages;
  for (int k = 0; k < N; ++k) {
    pages.push_back(page_of<std::uint16_t>(150, 9, k));  // 300-byte rows: several literal runs
    pages.back().packbits = true;
    pages.back().rows_per_strip = 4;
  }
  write_bytes(path, make_tiff(pages, true));
  expect_pattern<std::uint16_t>(path, 150, 9, N);
  auto in = open_sequence(path);
  AnyConstView f;
  ASSERT_TRUE(in->next(f));
  const void* buf = f.data;
  while (in->next(f)) EXPECT_EQ(f.data, buf);
}

TEST(Tiff, ReadsTiledPages) {
  // 37x21 in 16x16 tiles: 3x2 tiles with partial tiles on the right and bottom edges.
  const std::string dir = scratch();
  for (bool big : {false, true}) {
    std::vector<TiffPage> u16, f32;
    for (int k = 0; k < N; ++k) {
      u16.push_back(page_of<std::uint16_t>(37, 21, k));
      u16.back().tile = 16;
      f32.push_back(page_of<float>(37, 21, k));
      f32.back().tile = 16;
    }
    write_bytes(dir + "/t16.tif", make_tiff(u16, big));
    expect_pattern<std::uint16_t>(dir + "/t16.tif", 37, 21, N);
    write_bytes(dir + "/tf.tif", make_tiff(f32, big));
    expect_pattern<float>(dir + "/tf.tif", 37, 21, N);
  }
}

TEST(Tiff, RejectsUnsupportedPixelFormats) {
  const std::string dir = scratch();
  TiffPage rgb = page_of<std::uint8_t>(W, H, 0);
  rgb.samples = 3;
  rgb.photometric = 2;
  rgb.data.resize(rgb.data.size() * 3, 9);
  write_bytes(dir + "/rgb.tif", make_tiff({rgb}, false));
  expect_error<DataError>([&] { open_sequence(dir + "/rgb.tif"); },
                          {dir + "/rgb.tif", "frame 0", "3 samples per pixel"});
  TiffPage s16 = page_of<std::uint16_t>(W, H, 0);
  s16.sample_format = 2;
  write_bytes(dir + "/s16.tif", make_tiff({s16}, false));
  expect_error<DataError>([&] { open_sequence(dir + "/s16.tif"); },
                          {dir + "/s16.tif", "unsupported TIFF pixel format"});
}

TEST(Tiff, PagesOfAnotherShapeAreRejectedByFrame) {
  const std::string path = scratch() + "/mixed.tif";
  write_bytes(
      path,
      make_tiff({page_of<std::uint16_t>(W, H, 0), page_of<std::uint16_t>(W + 1, H, 1)}, false));
  auto in = open_sequence(path);
  EXPECT_EQ(in->info().frames, 2);
  AnyConstView f;
  EXPECT_TRUE(in->next(f));
  expect_error<DataError>([&] { in->next(f); }, {path, "frame 1", "14x7", "13x7"});
}

TEST(Tiff, TruncatedPixelDataNamesFrame) {
  const std::string dir = scratch();
  std::vector<TiffPage> pages;
  for (int k = 0; k < N; ++k) pages.push_back(page_of<std::uint16_t>(W, H, k));
  auto bytes = make_tiff(pages, false, /*data_last=*/true);
  bytes.resize(bytes.size() - 60);  // cuts into the last page's pixels
  const std::string path = dir + "/cut.tif";
  write_bytes(path, bytes);
  std::string err;
  const std::string spam = read_all_capturing(dir, path, err);
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("frame 2"), std::string::npos) << err;
  EXPECT_EQ(spam, "") << "libtiff wrote to stderr";
}

TEST(Tiff, TruncatedWrittenFileIsRejected) {
  const std::string dir = scratch();
  const std::string path = dir + "/seq.tif";
  write_pattern<std::uint16_t>(path, W, H, N);
  auto bytes = read_bytes(path);
  bytes.resize(bytes.size() * 2 / 3);
  write_bytes(path, bytes);
  std::string err;
  const std::string spam = read_all_capturing(dir, path, err);
  EXPECT_NE(err.find(path + ": frame "), std::string::npos) << err;
  EXPECT_EQ(spam, "");
}

TEST(Tiff, CorruptHeaderIsADataError) {
  const std::string dir = scratch();
  const std::string path = dir + "/junk.tif";
  write_bytes(path, {'I', 'I', 42, 0, 0xff, 0xff, 0xff, 0x7f, 1, 2, 3});
  std::string err;
  const std::string spam = capture_stderr(dir + "/stderr.txt", [&] {
    try {
      open_sequence(path);
    } catch (const DataError& e) {
      err = e.what();
    }
  });
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_EQ(spam, "");
  write_bytes(path, {'n', 'o', 't', ' ', 'a', ' ', 't', 'i', 'f', 'f'});
  expect_error<DataError>([&] { open_sequence(path); }, {path, "not a readable TIFF"});
}

TEST(Tiff, ZeroFramesCannotBeCommitted) {
  const std::string dir = scratch();
  auto out = create_sequence(dir + "/none.tif", W, H, PixelType::u16);
  EXPECT_THROW(out->commit(), InvalidArgument);
  out.reset();
  EXPECT_TRUE(list_dir(dir).empty());
}
