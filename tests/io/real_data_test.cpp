// SPDX-License-Identifier: Apache-2.0
// Real camera files from ../shared/data (skipped when absent): Lepton raw dumps, Seek PNG,
// INFRARED100 gray-as-RGB PNGs.
#include <algorithm>
#include <cmath>

#include "io_test_util.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

struct Range {
  int lo = 1 << 30, hi = -1;
};

Range range_u16(const AnyConstView& f) {
  Range r;
  const auto v = f.as<std::uint16_t>();
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) {
      r.lo = std::min<int>(r.lo, v(x, y));
      r.hi = std::max<int>(r.hi, v(x, y));
    }
  return r;
}

}  // namespace

TEST(RealData, LeptonRawAndHeaderedDumpGiveIdenticalFrames) {
  const std::string data = shared_data();
  if (data.empty()) GTEST_SKIP() << "no shared data at " << IRNUC_SHARED_DATA;
  const std::string raw = data + "/lepton3/lepton3_hand_2be2555_100x120x160_u16le.raw";
  const std::string dat = data + "/lepton3/lepton3_hand_2be2555_with_headers.dat";
  auto a = open_sequence(raw, RawHints{160, 120, PixelType::u16});
  auto b = open_sequence(dat, RawHints{160, 120, PixelType::u16, false, 0, 32});
  ASSERT_EQ(a->info().frames, 100);
  ASSERT_EQ(b->info().frames, 100);
  AnyConstView fa, fb;
  Range all;
  int same = 0;
  while (a->next(fa)) {
    ASSERT_TRUE(b->next(fb));
    same += frame_values<std::uint16_t>(fa) == frame_values<std::uint16_t>(fb);
    const Range r = range_u16(fa);
    all.lo = std::min(all.lo, r.lo);
    all.hi = std::max(all.hi, r.hi);
  }
  EXPECT_FALSE(b->next(fb));
  EXPECT_EQ(same, 100);
  // 14-bit Lepton data around 2900..4200 DN (byte-swapped reads would be far outside).
  EXPECT_GE(all.lo, 2800);
  EXPECT_LE(all.hi, 4300);
  EXPECT_GT(all.hi - all.lo, 500);
  // Read as if headerless, the headered dump does not divide into frames.
  expect_error<DataError>(
      [&] {
        open_sequence(dat, RawHints{160, 120, PixelType::u16});
      },
      {dat, "frame 100", "expected 38400 bytes", "got 3200"});
}

TEST(RealData, SecondLeptonSequenceRange) {
  const std::string data = shared_data();
  if (data.empty()) GTEST_SKIP() << "no shared data at " << IRNUC_SHARED_DATA;
  auto in = open_sequence(data + "/lepton3/lepton3_hand_abac0ab_100x120x160_u16le.raw",
                          RawHints{160, 120, PixelType::u16});
  AnyConstView f;
  Range all;
  while (in->next(f)) {
    const Range r = range_u16(f);
    all.lo = std::min(all.lo, r.lo);
    all.hi = std::max(all.hi, r.hi);
  }
  EXPECT_EQ(in->index(), 100);
  EXPECT_GE(all.lo, 2800);
  EXPECT_LE(all.hi, 4300);
}

TEST(RealData, SeekFlatField16BitPng) {
  const std::string data = shared_data();
  if (data.empty()) GTEST_SKIP() << "no shared data at " << IRNUC_SHARED_DATA;
  const std::string path = data + "/seek/ffc_seek_compact_pro_320x240_u16.png";
  auto in = open_sequence(path);
  EXPECT_EQ(in->info().width, 320);
  EXPECT_EQ(in->info().height, 240);
  EXPECT_EQ(in->info().type, PixelType::u16);
  AnyConstView f;
  ASSERT_TRUE(in->next(f));
  const Range r = range_u16(f);
  EXPECT_EQ(r.lo, 15289);
  EXPECT_EQ(r.hi, 15828);
  const Frame<float> img = read_image(path);
  EXPECT_EQ(img(17, 33), static_cast<float>(f.as<std::uint16_t>()(17, 33)));
}

TEST(RealData, Infrared100GrayStoredAsRgb) {
  const std::string data = shared_data();
  if (data.empty()) GTEST_SKIP() << "no shared data at " << IRNUC_SHARED_DATA;
  const Frame<float> img = read_image(data + "/infrared100/101.png");
  ASSERT_EQ(img.width(), 640);
  ASSERT_EQ(img.height(), 480);
  float lo = 1e9f, hi = -1e9f;
  for (std::size_t i = 0; i < img.pixels(); ++i) {
    lo = std::min(lo, img.data()[i]);
    hi = std::max(hi, img.data()[i]);
    ASSERT_EQ(img.data()[i], std::floor(img.data()[i]));
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 255.0f);
  EXPECT_GT(hi - lo, 50.0f);  // a real scene, not a flat or black decode
  // The folder reads as a 12-frame sequence in natural order (11.png first).
  auto in = open_sequence(data + "/infrared100");
  EXPECT_EQ(in->info().frames, 12);
  EXPECT_EQ(in->info().type, PixelType::u8);
  const Frame<float> first = read_image(data + "/infrared100/11.png");
  AnyConstView f;
  ASSERT_TRUE(in->next(f));
  EXPECT_EQ(static_cast<float>(f.as<std::uint8_t>()(320, 240)), first(320, 240));
  ASSERT_TRUE(in->next(f));
  EXPECT_EQ(static_cast<float>(f.as<std::uint8_t>()(100, 100)), img(100, 100));  // 101.png
}
