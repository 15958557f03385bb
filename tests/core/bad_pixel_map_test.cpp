// SPDX-License-Identifier: Apache-2.0
// The bad-pixel detector's known answers: planted dead, stuck, hot and blinking pixels in a
// moving scene and in a flat field are all found, with few false positives.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "irnuc/bad_pixels.hpp"
#include "irnuc/error.hpp"

using namespace irnuc;

namespace {

constexpr int kW = 96, kH = 72;

struct Planted {
  std::set<int> dead, stuck, hot, blink;
};

// 300 frames (or 1 frame of a flat field) of 14-bit data through a fixed pattern (σ_gain 3 %,
// σ_bias 150 DN) with 4 DN noise, with planted defects at distinct random pixels: 12 dead
// (≈ 0 DN), 12 stuck (a constant mid level; sequences only), 12 hot (+40 σ of the pattern's
// spread: a weak hot pixel, but far outside its neighbours) and 12 blinking (+600 DN on a
// random third of the frames; sequences only).
std::vector<std::vector<std::uint16_t>> make(bool flat, int frames, Planted& p) {
  std::mt19937 rng(flat ? 11 : 12);
  std::vector<float> gain(kW * kH), bias(kW * kH);
  std::normal_distribution<float> g(1.0f, 0.03f), b(0.0f, 150.0f), n(0.0f, 4.0f);
  for (auto& v : gain) v = g(rng);
  for (auto& v : bias) v = b(rng);
  std::uniform_int_distribution<int> pick(0, kW * kH - 1);
  std::set<int> used;
  auto plant = [&](std::set<int>& s) {
    while (s.size() < 12) {
      // Away from the outermost ring, where sequences do not judge blinking (one-sided
      // residual; docs/methods.md).
      const int i = pick(rng), x = i % kW, y = i / kW;
      if (x == 0 || y == 0 || x == kW - 1 || y == kH - 1) continue;
      if (used.insert(i).second) s.insert(i);
    }
  };
  plant(p.dead);
  plant(p.hot);
  if (!flat) {
    plant(p.stuck);
    plant(p.blink);
  }
  std::uniform_int_distribution<int> coin(0, 2);
  std::vector<std::vector<std::uint16_t>> seq;
  for (int k = 0; k < frames; ++k) {
    std::vector<std::uint16_t> f(kW * kH);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const int i = y * kW + x;
        const double u = x + 0.8 * k, v = y + 0.35 * k;
        const double s = flat ? 6000.0
                              : 6000 + 2500 * std::sin(u / 9.0) * std::cos(v / 7.0) +
                                    800 * std::sin(u / 3.1 + v / 4.3);
        double val = gain[i] * s + bias[i] + n(rng);
        if (p.dead.count(i)) val = 3 + n(rng) * 0.25;
        if (p.stuck.count(i)) val = 7000;
        if (p.hot.count(i)) val += 40 * 150;
        if (p.blink.count(i) && coin(rng) == 0) val += 600;
        f[i] = static_cast<std::uint16_t>(std::clamp(std::lround(val), 0L, 16383L));
      }
    seq.push_back(std::move(f));
  }
  return seq;
}

void check(const Frame<std::uint8_t>& map, const Planted& p, int max_false) {
  auto kind = [&](int i) { return static_cast<BadPixelKind>(map.data()[i]); };
  for (int i : p.dead) EXPECT_EQ(kind(i), BadPixelKind::dead) << "dead " << i;
  for (int i : p.stuck) EXPECT_EQ(kind(i), BadPixelKind::dead) << "stuck " << i;
  for (int i : p.hot) EXPECT_EQ(kind(i), BadPixelKind::hot) << "hot " << i;
  for (int i : p.blink) EXPECT_EQ(kind(i), BadPixelKind::blinking) << "blinking " << i;
  int extra = 0;
  for (int i = 0; i < kW * kH; ++i)
    if (map.data()[i] && !p.dead.count(i) && !p.stuck.count(i) && !p.hot.count(i) &&
        !p.blink.count(i))
      ++extra;
  EXPECT_LE(extra, max_false) << "false positives";
}

}  // namespace

TEST(BadPixelDetector, FindsPlantedDefectsInAMovingSequence) {
  Planted p;
  const auto seq = make(false, 300, p);
  BadPixelDetector d(kW, kH, false);
  for (const auto& f : seq) d.add(ConstView<std::uint16_t>(f.data(), kW, kH));
  EXPECT_EQ(d.frames(), 300);
  check(d.detect({}), p, kW * kH / 1000);  // ≤ 0.1 % false positives
}

TEST(BadPixelDetector, FindsPlantedDefectsInAFlatField) {
  Planted p;
  const auto one = make(true, 1, p);
  BadPixelDetector d(kW, kH, true);
  d.add(ConstView<std::uint16_t>(one[0].data(), kW, kH));
  BadPixelOptions o;
  o.flat = true;
  check(d.detect(o), p, kW * kH / 1000);
}

TEST(BadPixelDetector, FlatSequenceFindsBlinking) {
  // A flat sequence with blinking pixels: the temporal std judges them.
  Planted p;
  auto seq = make(true, 50, p);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, kW * kH - 1), coin(0, 1);
  std::set<int> blink;
  while (blink.size() < 6) {
    const int i = pick(rng);
    if (!p.dead.count(i) && !p.hot.count(i)) blink.insert(i);
  }
  for (auto& f : seq)
    for (int i : blink)
      if (coin(rng)) f[i] = static_cast<std::uint16_t>(f[i] + 400);
  p.blink = blink;
  BadPixelDetector d(kW, kH, true);
  for (const auto& f : seq) d.add(ConstView<std::uint16_t>(f.data(), kW, kH));
  BadPixelOptions o;
  o.flat = true;
  check(d.detect(o), p, kW * kH / 1000);
}

TEST(BadPixelDetector, NonFiniteSamplesAreDeadAndOptionsAreChecked) {
  BadPixelDetector d(8, 8, false);
  EXPECT_THROW(d.detect({}), InvalidArgument);  // no frames
  Frame<float> f(8, 8);
  for (std::size_t i = 0; i < f.pixels(); ++i) f.data()[i] = 100.0f + static_cast<float>(i % 3);
  f(2, 3) = std::nanf("");
  d.add(f.view());
  const Frame<std::uint8_t> m = d.detect({});
  EXPECT_EQ(static_cast<BadPixelKind>(m(2, 3)), BadPixelKind::dead);
  BadPixelOptions o;
  o.window = 4;
  EXPECT_THROW(d.detect(o), InvalidArgument);
  o = {};
  o.hot_z = 0;
  EXPECT_THROW(d.detect(o), InvalidArgument);
  Frame<float> wrong(8, 7);
  EXPECT_THROW(d.add(wrong.view()), InvalidArgument);
}
