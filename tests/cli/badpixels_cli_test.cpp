// SPDX-License-Identifier: Apache-2.0
// `irnuc badpixels` and `irnuc correct --bad-pixels`: planted defects found and replaced, map
// formats, errors; the Lepton dump as a real case (skipped when absent).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"

namespace fs = std::filesystem;
using namespace irnuc;
using irnuc::test::CliRun;

namespace {

constexpr int kW = 64, kH = 48;
// Hot pixels far enough from each other and the border that their 3×3 neighbours are healthy.
const std::vector<std::pair<int, int>> kHot = {{10, 10}, {40, 20}, {55, 40}};
const std::pair<int, int> kDead = {20, 30}, kBlink = {30, 8};

class BadPixelsCli : public irnuc::test::CliFixture {
 protected:
  // 200 frames of a panning scene through a fixed pattern, with the planted defects.
  void write_sequence(const std::string& name) {
    std::mt19937 rng(4);
    std::normal_distribution<float> n(0.0f, 3.0f), b(0.0f, 60.0f);
    std::vector<float> bias(kW * kH);
    for (auto& v : bias) v = b(rng);
    auto w = create_sequence((dir / name).string(), kW, kH, PixelType::u16);
    Frame<std::uint16_t> f(kW, kH);
    for (int k = 0; k < 200; ++k) {
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          const double u = x + 0.7 * k, v = y + 0.3 * k;
          double val = 5000 + 1500 * std::sin(u / 8.0) * std::cos(v / 6.0) +
                       bias[static_cast<std::size_t>(y) * kW + x] + n(rng);
          for (auto [hx, hy] : kHot)
            if (x == hx && y == hy) val += 3000;
          if (x == kDead.first && y == kDead.second) val = 0;
          if (x == kBlink.first && y == kBlink.second && k % 3 == 1) val += 800;  // on in the last
          f(x, y) = static_cast<std::uint16_t>(std::lround(std::max(0.0, val)));
        }
      w->write(f.view());
    }
    w->commit();
  }
  Frame<float> last_frame(const std::string& name) {
    auto r = open_sequence((dir / name).string());
    AnyConstView v;
    Frame<float> out(r->info().width, r->info().height);
    while (r->next(v)) to_float(v, out.view());
    return out;
  }
};

float neighbours(const Frame<float>& f, int x, int y) {
  double s = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) s += f(x + dx, y + dy);
  return static_cast<float>(s / 8);
}

}  // namespace

TEST_F(BadPixelsCli, FindsPlantedDefectsAndCorrectReplacesThem) {
  write_sequence("seq.npy");
  CliRun r = run("badpixels seq.npy -o map.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("1 dead, 3 hot, 1 blinking"), std::string::npos) << r.err;
  const Frame<float> map = read_image((dir / "map.png").string());
  for (auto [x, y] : kHot) EXPECT_EQ(map(x, y), 170.0f) << x << "," << y;
  EXPECT_EQ(map(kDead.first, kDead.second), 85.0f);
  EXPECT_EQ(map(kBlink.first, kBlink.second), 255.0f);
  ASSERT_EQ(run("badpixels seq.npy -o map.npy").status, 0);
  const Frame<float> mnpy = read_image((dir / "map.npy").string());
  EXPECT_EQ(mnpy(kHot[0].first, kHot[0].second), 2.0f);
  // An (H, W) array, as NumPy indexes a map, not a (1, H, W) sequence (issue 20 item 9).
  const std::string npy = irnuc::test::slurp(dir / "map.npy");
  EXPECT_NE(npy.find("'shape': (48, 64), }"), std::string::npos) << npy.substr(0, 128);
  EXPECT_EQ((npy.find('\n') + 1) % 64, 0u) << "data 64-byte aligned";
  EXPECT_EQ(npy.size(), npy.find('\n') + 1 + 48u * 64u);
  ASSERT_EQ(run("correct seq.npy -o m2.npy --bad-pixels map.npy").status, 0);  // read back

  // The methods learn a steady hot pixel's offset as pattern, but not a blinking one: without
  // the map it stands out of the last frame (where it is on). With the map every mapped pixel
  // outputs its neighbours' mean.
  for (const char* m : {"kalman-robust", "kalman-dg", "lms", "highpass"}) {
    SCOPED_TRACE(m);
    ASSERT_EQ(run(std::string("correct seq.npy -o plain.npy --method ") + m).status, 0);
    r = run(std::string("correct seq.npy -o mapped.npy --bad-pixels map.png --meta meta.json "
                        "--method ") +
            m);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(irnuc::test::slurp(dir / "meta.json").find("\"pixels\": 5"), std::string::npos);
    const Frame<float> plain = last_frame("plain.npy"), mapped = last_frame("mapped.npy");
    std::vector<std::pair<int, int>> all = kHot;
    all.push_back(kDead);
    all.push_back(kBlink);
    for (auto [x, y] : all)
      EXPECT_NEAR(mapped(x, y), neighbours(mapped, x, y), 1e-2f) << x << "," << y;
    const auto [bx, by] = kBlink;
    EXPECT_GT(std::fabs(plain(bx, by) - neighbours(plain, bx, by)), 200.0f);
  }
}

TEST_F(BadPixelsCli, FlatFieldAndErrors) {
  write_sequence("seq.npy");
  // A wrong-sized map is a usage error naming the map; nothing is written.
  Frame<std::uint8_t> small(8, 8);
  auto w = create_sequence((dir / "small.png").string(), 8, 8, PixelType::u8);
  w->write(small.view());
  w->commit();
  CliRun r = run("correct seq.npy -o out.npy --bad-pixels small.png");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("small.png is 8x8 but the frames are 64x48"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  r = run("correct seq.npy -o out.npy --bad-pixels missing.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(run("badpixels seq.npy -o map.txt").status, 1);
  EXPECT_EQ(run("badpixels seq.npy -o map.png --from nowhere").status, 1);
  EXPECT_EQ(run("badpixels seq.npy -o map.png --window 4").status, 1);
  EXPECT_FALSE(fs::exists(dir / "map.png"));
  // --from flat on one frame of a flat field: dead and hot only.
  Frame<std::uint16_t> flat(kW, kH);
  for (std::size_t i = 0; i < flat.pixels(); ++i)
    flat.data()[i] = static_cast<std::uint16_t>(4000 + (i * 7919) % 13);
  flat(3, 4) = 9000;
  flat(50, 40) = 2;
  auto fw = create_sequence((dir / "flat.png").string(), kW, kH, PixelType::u16);
  fw->write(flat.view());
  fw->commit();
  r = run("badpixels flat.png --from flat -o fmap.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("2 bad pixels"), std::string::npos) << r.err;
  const Frame<float> fm = read_image((dir / "fmap.npy").string());
  EXPECT_EQ(fm(3, 4), 2.0f);
  EXPECT_EQ(fm(50, 40), 1.0f);
}

TEST_F(BadPixelsCli, AllBadMultiFrameAndInvertedMaps) {
  write_sequence("seq.npy");
  auto map_file = [&](const std::string& name, int frames, auto bad) {
    auto w = create_sequence((dir / name).string(), kW, kH, PixelType::u8);
    Frame<std::uint8_t> m(kW, kH);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) m(x, y) = bad(x, y) ? 1 : 0;
    for (int k = 0; k < frames; ++k) w->write(m.view());
    w->commit();
  };
  // Every pixel bad: no valid sample is left (the output would be all zero); refused.
  map_file("all.npy", 1, [](int, int) { return true; });
  CliRun r = run("correct seq.npy -o out.npy --bad-pixels all.npy");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("all.npy: kalman-robust: the bad-pixel map marks every pixel bad"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  // A stack of maps is refused, not cut to its first frame.
  map_file("stack.npy", 3, [](int x, int y) { return x == 1 && y == 1; });
  r = run("correct seq.npy -o out.npy --bad-pixels stack.npy");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("stack.npy: a bad-pixel map is one image, but this file holds 3 frames"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  // More than half bad: corrected, with a note that the map may be inverted.
  map_file("inv.npy", 1, [](int x, int y) { return !(x == 5 && y == 5); });
  r = run("correct seq.npy -o out.npy --bad-pixels inv.npy");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("inv.npy marks 100.0 % of the pixels bad (nonzero = bad): is it inverted?"),
            std::string::npos)
      << r.err;
  // A few bad pixels: no note.
  map_file("one.npy", 1, [](int x, int y) { return x == 1 && y == 1; });
  r = run("correct seq.npy -o out2.npy --bad-pixels one.npy");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("inverted"), std::string::npos) << r.err;
}

TEST_F(BadPixelsCli, LeptonDump) {
  const fs::path raw =
      fs::path(IRNUC_SHARED_DATA) / "lepton3" / "lepton3_hand_2be2555_100x120x160_u16le.raw";
  if (!fs::exists(raw)) GTEST_SKIP() << "no real data at " << raw << " (../shared/data absent)";
  const std::string in = "'" + raw.string() + "' --width 160 --height 120";
  CliRun r = run("badpixels " + in + " -o map.png");
  ASSERT_EQ(r.status, 0) << r.err;
  // A shutter-corrected camera: a handful of flagged pixels at most, not a pattern.
  const Frame<float> map = read_image((dir / "map.png").string());
  int bad = 0;
  for (std::size_t i = 0; i < map.pixels(); ++i) bad += map.data()[i] != 0;
  EXPECT_LT(bad, 160 * 120 / 200) << r.err;
  r = run("correct " + in + " -o out.npy --bad-pixels map.png");
  ASSERT_EQ(r.status, 0) << r.err;
}
