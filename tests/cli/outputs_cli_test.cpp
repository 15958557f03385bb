// SPDX-License-Identifier: Apache-2.0
// `irnuc correct`'s default output types (issue 20, item 6) and its summary line for a frame
// range (item 9): image outputs keep the input's bit depth and say so; a float32 output of an
// integer input is announced once, with --out-dtype suggested.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"

using namespace irnuc;
using irnuc::test::CliRun;

namespace {

class Outputs : public irnuc::test::CliFixture {
 protected:
  // An 8-bit sequence with a column pattern over a moving ramp, values 28..219.
  void eight_bit(const std::string& name, int frames) {
    auto w = create_sequence((dir / name).string(), 40, 30, PixelType::u8);
    Frame<std::uint8_t> f(40, 30);
    for (int k = 0; k < frames; ++k) {
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x)
          f(x, y) = static_cast<std::uint8_t>(28 + (x * 3 + y * 2 + k) % 170 + (x % 3) * 7);
      w->write(ConstView<std::uint8_t>(f.view()));
    }
    w->commit();
  }
  static std::size_t count(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
  }
};

}  // namespace

TEST_F(Outputs, ImagesKeepTheInputsBitDepth) {
  eight_bit("in8.npy", 12);
  CliRun r = run("correct in8.npy -o png/");
  ASSERT_EQ(r.status, 0) << r.err;
  auto png = open_sequence((dir / "png").string() + "/");
  EXPECT_EQ(png->info().type, PixelType::u8) << "8-bit input, 8-bit PNGs";
  EXPECT_NE(r.err.find("8-bit"), std::string::npos) << r.err;  // and says so
  EXPECT_NE(r.err.find("--out-dtype"), std::string::npos) << r.err;
  // Type and stretch asked for explicitly: no note, the type asked for.
  r = run("correct in8.npy -o png16/ --out-dtype u16 --display none");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(open_sequence((dir / "png16").string() + "/")->info().type, PixelType::u16);
  EXPECT_EQ(r.err.find("note"), std::string::npos) << r.err;
  // A 16-bit input keeps 16 bits.
  ASSERT_EQ(run("simulate --size 32x24 --frames 8 -o in16.npy --truth t.npy").status, 0);
  r = run("correct in16.npy -o p16/");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(open_sequence((dir / "p16").string() + "/")->info().type, PixelType::u16);
}

// A 14-bit camera's DN (about 3000 of 65535) in a 16-bit PNG show black in an image viewer: PNG
// and PGM are stretched for viewing unless --display says otherwise, and the run says so.
TEST_F(Outputs, ImagesAreStretchedForViewingByDefault) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 20 -o in16.npy --truth t.npy").status, 0);
  CliRun r = run("correct in16.npy -o png/");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count(r.err,
                  "display-stretched for viewing (--display auto, the default for "
                  "PNG/PGM; --display none"),
            1u)
      << r.err;
  auto png = open_sequence((dir / "png").string() + "/");
  ASSERT_EQ(png->info().type, PixelType::u16);
  AnyConstView v;
  std::uint16_t lo = 65535, hi = 0;
  while (png->next(v))
    for (int y = 0; y < v.height; ++y)
      for (int x = 0; x < v.width; ++x) {
        lo = std::min(lo, v.as<std::uint16_t>()(x, y));
        hi = std::max(hi, v.as<std::uint16_t>()(x, y));
      }
  // The AGC maps its 0.5 %..99.5 % percentiles to 0..65535: the picture spans the range.
  EXPECT_EQ(lo, 0) << "stretched";
  EXPECT_EQ(hi, 65535) << "stretched";
  // --display none keeps the corrected values (the simulated scene's DN, far below 65535).
  r = run("correct in16.npy -o raw/ --display none");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("not stretched"), std::string::npos) << r.err;
  png = open_sequence((dir / "raw").string() + "/");
  lo = 65535;
  hi = 0;
  while (png->next(v))
    for (int y = 0; y < v.height; ++y)
      for (int x = 0; x < v.width; ++x) {
        lo = std::min(lo, v.as<std::uint16_t>()(x, y));
        hi = std::max(hi, v.as<std::uint16_t>()(x, y));
      }
  // The simulated scene lies around 23000..33000 DN: a band of the range, not all of it.
  EXPECT_GT(lo, 10000) << "unstretched";
  EXPECT_LT(hi, 50000) << "unstretched";
}

// TIFF stays a data format: float32 with the values as they are, said once with the flags that
// give a viewable TIFF instead.
TEST_F(Outputs, TiffKeepsTheNumbersAndSaysHowToView) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 10 -o in16.npy --truth t.npy").status, 0);
  CliRun r = run("correct in16.npy -o out.tif");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(open_sequence((dir / "out.tif").string())->info().type, PixelType::f32);
  EXPECT_EQ(count(r.err, "float32 TIFF, the corrected values as they are"), 1u) << r.err;
  EXPECT_EQ(count(r.err, "--out-dtype u16 --display auto"), 1u) << r.err;
  r = run("correct in16.npy -o view.tif --out-dtype u16 --display auto");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("note"), std::string::npos) << r.err;
  EXPECT_EQ(open_sequence((dir / "view.tif").string())->info().type, PixelType::u16);
}

TEST_F(Outputs, FloatOutputOfIntegerInputIsAnnouncedOnce) {
  eight_bit("in8.npy", 30);
  CliRun r = run("correct in8.npy -o out.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(open_sequence((dir / "out.npy").string())->info().type, PixelType::f32);
  EXPECT_EQ(count(r.err, "float32"), 1u) << r.err;
  EXPECT_EQ(count(r.err, "--out-dtype"), 1u) << r.err;
  r = run("correct in8.npy -o out8.npy --out-dtype u8");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("float32"), std::string::npos) << r.err;
  EXPECT_EQ(open_sequence((dir / "out8.npy").string())->info().type, PixelType::u8);
  r = run("correct in8.npy -o q.npy -q");
  EXPECT_EQ(r.err, "");
}

TEST_F(Outputs, SummaryCountsTheFramesWrittenAndCorrected) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 60 -o raw.npy --truth t.npy").status, 0);
  CliRun r = run("correct raw.npy --frames 50:60 -o part.npy --out-dtype f32");
  ASSERT_EQ(r.status, 0) << r.err;
  // 10 frames written, 60 corrected (the filter learns from frames 0..49): the Mpix/s is over
  // the 60, and the line says so.
  EXPECT_NE(r.err.find("10 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("60 corrected"), std::string::npos) << r.err;
  r = run("correct raw.npy --frames 50:60 --start-at-range -o part.npy --out-dtype f32");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("corrected"), std::string::npos) << r.err;  // 10 of 10: nothing to add
}

// `irnuc convert` to PNG/PGM stretches for viewing as `irnuc correct` does, says so once, and
// --display none copies the values; a data format (npy) keeps the values and the type.
TEST_F(Outputs, ConvertStretchesImagesLikeCorrect) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 6 -o in16.npy --truth t.npy").status, 0);
  auto range = [&](const std::string& path) {
    auto s = open_sequence((dir / path).string());
    EXPECT_EQ(s->info().type, PixelType::u16) << path;
    AnyConstView v;
    std::uint16_t lo = 65535, hi = 0;
    while (s->next(v))
      for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x) {
          lo = std::min(lo, v.as<std::uint16_t>()(x, y));
          hi = std::max(hi, v.as<std::uint16_t>()(x, y));
        }
    return std::make_pair(lo, hi);
  };
  CliRun r = run("convert in16.npy --frames 2:3 -o one.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count(r.err, "display-stretched for viewing (--display auto, the default for PNG/PGM"),
            1u)
      << r.err;
  EXPECT_NE(r.err.find("1 frame -> one.png (u16, display-stretched)"), std::string::npos) << r.err;
  EXPECT_EQ(range("one.png"), std::make_pair(std::uint16_t{0}, std::uint16_t{65535}));
  r = run("convert in16.npy -o pgm/ --display none");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("stretched"), std::string::npos) << r.err;
  // The simulated scene lies around 23000..33000 DN: copied, not stretched.
  const auto [lo, hi] = range("pgm/");
  EXPECT_GT(lo, 10000);
  EXPECT_LT(hi, 50000);
  r = run("convert in16.npy -o copy.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("stretched"), std::string::npos) << r.err;
  EXPECT_EQ(range("copy.npy"), range("in16.npy"));
}
