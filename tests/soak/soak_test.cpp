// SPDX-License-Identifier: Apache-2.0
// Soak test (ctest label "soak"): 10^5 frames of 64×64 through every method, plain and with
// dead, stuck, hot, blinking, NaN and Inf pixels: no non-finite output, no output beyond
// [min − range, max + range] of the frame's finite input, memory flat.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/two_point.hpp"

using namespace irnuc;

namespace {

constexpr int kW = 64, kH = 64;
constexpr long kFrames = 100000;

long rss_kib() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long size = 0, res = 0;
  const int n = std::fscanf(f, "%ld %ld", &size, &res);
  std::fclose(f);
  return n == 2 ? res * 4 : -1;  // 4 KiB pages
}

// A 14-bit sequence cheap enough for 10^5 frames: a 256×256 smooth texture panned with a
// velocity that changes every few hundred frames (including long still stretches, which teach
// a Kalman filter nothing and let its covariance drift), seen through a fixed gain/bias
// pattern, with noise from a bank of 61 pre-drawn frames and a slow global level drift.
struct Source {
  std::vector<float> tex, gain, bias, noise;
  double px = 0, py = 0, vx = 0.7, vy = 0.3;
  std::mt19937 rng{2024};
  Source() : tex(256 * 256), gain(kW * kH), bias(kW * kH), noise(61 * kW * kH) {
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        const double a = 2 * M_PI * x / 256, b = 2 * M_PI * y / 256;
        tex[static_cast<std::size_t>(y) * 256 + x] =
            static_cast<float>(7000 + 2500 * std::sin(3 * a) * std::cos(2 * b) +
                               1500 * std::sin(7 * a + 5 * b) + 800 * std::cos(13 * b - 4 * a));
      }
    std::normal_distribution<float> g(1.0f, 0.05f), o(0.0f, 300.0f), n(0.0f, 3.0f);
    for (auto& v : gain) v = g(rng);
    for (auto& v : bias) v = o(rng);
    for (auto& v : noise) v = n(rng);
  }
  void frame(long k, float* out) {
    if (k % 500 == 0) {
      std::uniform_int_distribution<int> kind(0, 3);
      std::uniform_real_distribution<double> v(-1.5, 1.5);
      const int c = kind(rng);
      vx = c == 0 ? 0.0 : v(rng);  // one stretch in four is still
      vy = c == 0 ? 0.0 : v(rng);
    }
    px += vx;
    py += vy;
    const int ox = static_cast<int>(std::floor(px)), oy = static_cast<int>(std::floor(py));
    const float level =
        static_cast<float>(1000 * std::sin(2 * M_PI * static_cast<double>(k) / 20000.0));
    const float* nz = noise.data() + static_cast<std::size_t>(k % 61) * kW * kH;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * kW + x;
        const float s = tex[static_cast<std::size_t>((y + oy) & 255) * 256 + ((x + ox) & 255)];
        out[i] = std::clamp(gain[i] * (s + level) + bias[i] + nz[i], 0.0f, 16383.0f);
      }
  }
};

// Planted defects: 20 dead (0), 20 stuck (a constant level), 20 hot (+4000 DN), 20 blinking
// (+3000 DN on a random half of the frames), 20 pixels NaN on 5 % of frames, one pixel +Inf
// on 1 % of frames, a NaN column for frames 30000..30999 and an all-NaN frame at 50000.
struct Defects {
  std::vector<int> dead, stuck, hot, blink, nan;
  int inf_px = 0;
  std::mt19937 rng{77};
  Defects() {
    std::uniform_int_distribution<int> p(0, kW * kH - 1);
    for (auto* v : {&dead, &stuck, &hot, &blink, &nan})
      for (int i = 0; i < 20; ++i) v->push_back(p(rng));
    inf_px = p(rng);
  }
  void apply(long k, float* f) {
    const float qnan = std::numeric_limits<float>::quiet_NaN();
    for (int i : dead) f[i] = 0;
    for (int i : stuck) f[i] = 9000;
    for (int i : hot) f[i] += 4000;
    std::uniform_int_distribution<int> coin(0, 99);
    for (int i : blink)
      if (coin(rng) < 50) f[i] += 3000;
    for (int i : nan)
      if (coin(rng) < 5) f[i] = qnan;
    if (coin(rng) < 1) f[inf_px] = std::numeric_limits<float>::infinity();
    if (k >= 30000 && k < 31000)
      for (int y = 0; y < kH; ++y) f[y * kW + 40] = qnan;
    if (k == 50000)
      for (int i = 0; i < kW * kH; ++i) f[i] = qnan;
  }
};

struct Case {
  std::string method;
  bool defects;
};

class Soak : public ::testing::TestWithParam<Case> {};

TEST_P(Soak, StaysFiniteBoundedAndFlat) {
  const Case c = GetParam();
  Calibration cal{Frame<float>(kW, kH), Frame<float>(kW, kH)};
  {
    std::mt19937 r(5);
    std::normal_distribution<float> g(1.0f, 0.05f), o(0.0f, 300.0f);
    for (std::size_t i = 0; i < cal.gain.pixels(); ++i) {
      cal.gain.data()[i] = g(r);
      cal.offset.data()[i] = o(r);
    }
  }
  MethodContext ctx;
  ctx.calibration = &cal;
  ParamMap params;
  for (const auto& s : method(c.method).params)
    if (s.name == "threads") params["threads"] = 1;
  auto cor = make_corrector(c.method, kW, kH, params, ctx);
  Source src;
  Defects def;
  Frame<float> in(kW, kH), out(kW, kH);
  long rss_start = 0, worst_frame = -1;
  double worst = 0;  // largest excess beyond the bound, in units of the frame's range
  for (long k = 0; k < kFrames; ++k) {
    src.frame(k, in.data());
    if (c.defects) def.apply(k, in.data());
    cor->process(in.view(), out.view());
    float lo = HUGE_VALF, hi = -HUGE_VALF;
    for (std::size_t i = 0; i < in.pixels(); ++i)
      if (std::isfinite(in.data()[i])) {
        lo = std::min(lo, in.data()[i]);
        hi = std::max(hi, in.data()[i]);
      }
    if (!(lo <= hi)) lo = hi = out.data()[0];  // all-NaN frame: only finiteness is checked
    const float range = hi - lo;
    for (std::size_t i = 0; i < out.pixels(); ++i) {
      const float v = out.data()[i];
      ASSERT_TRUE(std::isfinite(v)) << c.method << " frame " << k << " pixel " << i;
      const double excess = std::max(lo - range - v, v - (hi + range)) / std::max(range, 1.0f);
      if (excess > worst) {
        worst = excess;
        worst_frame = k;
      }
    }
    if (k == 2000) rss_start = rss_kib();
  }
  const long rss_end = rss_kib();
  // The bound [min − range, max + range] holds exactly (a few float ulps of slack).
  EXPECT_LE(worst, 1e-5) << c.method << (c.defects ? " with defects" : "")
                         << ": output beyond the bound by " << worst << " ranges at frame "
                         << worst_frame;
  // Memory flat: nothing grows with the frame count (generous: 2 MiB over 98,000 frames).
  EXPECT_LT(rss_end - rss_start, 2048) << "RSS " << rss_start << " -> " << rss_end << " KiB";
}

std::vector<Case> cases() {
  std::vector<Case> v;
  for (const auto& m : methods())
    for (bool d : {false, true}) v.push_back({m.name, d});
  return v;
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, Soak, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string n = i.param.method + (i.param.defects ? "_defects" : "");
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

}  // namespace
