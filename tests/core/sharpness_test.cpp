// SPDX-License-Identifier: Apache-2.0
// Temporal-difference sharpness: a hand-worked impulse, panned white noise against its closed
// form, static-pattern invariance, a blurred sequence, the streaming class and SequenceMetrics.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "irnuc/boxmean.hpp"
#include "irnuc/error.hpp"
#include "irnuc/metrics.hpp"

using namespace irnuc;

namespace {

Frame<float> filled(int w, int h, float v) {
  Frame<float> f(w, h);
  for (std::size_t i = 0; i < f.pixels(); ++i) f.data()[i] = v;
  return f;
}

// A textured scene panned by `shift` pixels a frame: every frame differs from the last.
std::vector<Frame<float>> panned(int w, int h, int frames, int shift, unsigned seed) {
  const int W = w + shift * frames;
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 100.f);
  std::vector<float> wide(static_cast<std::size_t>(W) * h);
  for (float& v : wide) v = 2000.f + g(rng);
  std::vector<Frame<float>> out;
  for (int k = 0; k < frames; ++k) {
    Frame<float> f(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        f.view()(x, y) = wide[static_cast<std::size_t>(y) * W + x + k * shift];
    out.push_back(std::move(f));
  }
  return out;
}

double mean_sharpness(const std::vector<Frame<float>>& seq) {
  TemporalSharpness t(seq[0].width(), seq[0].height());
  double s = 0;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const double v = t.next(seq[k].view());
    if (k == 0) {
      EXPECT_TRUE(std::isnan(v));
    } else {
      s += v;
    }
  }
  return s / static_cast<double>(seq.size() - 1);
}

}  // namespace

TEST(Sharpness, ImpulseKnownAnswer) {
  // The difference is one impulse of A at the centre of a 40×40 frame: the band-pass is
  // A/9 − A/289 on the 3×3 around it and −A/289 on the other 280 pixels of the 17×17, all
  // inside the interior (8..31 in each direction, 24×24 = 576 pixels).
  const float A = 289.f * 9.f;
  Frame<float> a = filled(40, 40, 100.f), b = filled(40, 40, 100.f);
  b.view()(20, 20) += A;
  const double in = A / 9.0 - A / 289.0, out = A / 289.0;
  const double expect = std::sqrt((9 * in * in + 280 * out * out) / 576.0);
  EXPECT_NEAR(temporal_sharpness(a.view(), b.view()), expect, 1e-9 * expect);
  EXPECT_NEAR(temporal_sharpness(b.view(), a.view()), expect, 1e-9 * expect);  // sign-free
  EXPECT_EQ(temporal_sharpness(a.view(), a.view()), 0.0);
}

TEST(Sharpness, GlobalChangesAreRemoved) {
  // A uniform step (AGC, drift) and a linear ramp carry no scene detail: the band-pass of
  // both is 0 in the interior (the two box means of a linear function are equal).
  Frame<float> a = filled(30, 24, 500.f), b(30, 24);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 30; ++x)
      b.view()(x, y) = 520.f + 0.5f * static_cast<float>(x) - 0.25f * static_cast<float>(y);
  EXPECT_NEAR(temporal_sharpness(a.view(), b.view()), 0.0, 1e-5);
}

TEST(Sharpness, PannedWhiteNoiseKnownAnswer) {
  // White noise of σ = 100 DN panned by 2 pixels a frame: the difference of two frames is
  // f(x+2, y) − f(x, y), so the band-pass h = box3 − box17 sees the noise through
  // g(p) = h(p + (2, 0)) − h(p), and the RMS is σ·sqrt(Σ g²) = σ·sqrt(2 Σh² − 2 Σ h(p)h(p+(2,0))).
  // Σh² = 1/9 − 1/289; the lag-2 sum is 3/81 (box3 with itself: 3 of 9 cells overlap)
  // − 2/289 (box3 inside box17, both ways) + 255/289² (box17 with itself: 15·17 cells).
  const double sum_h2 = 1.0 / 9 - 1.0 / 289;
  const double lag2 = 3.0 / 81 - 2.0 / 289 + 255.0 / (289.0 * 289.0);
  const double expect = 100.0 * std::sqrt(2 * sum_h2 - 2 * lag2);  // 38.60 DN
  // 11 differences of 240 × 176 interior pixels (the frames share the panned columns, so
  // they are not independent): the estimate is within ~2 % of the expectation.
  EXPECT_NEAR(mean_sharpness(panned(256, 192, 12, 2, 7)), expect, 0.05 * expect);
  // Panning by one pixel instead: the lag-1 sum is 6/81 − 2/289 + 272/289².
  const double lag1 = 6.0 / 81 - 2.0 / 289 + 272.0 / (289.0 * 289.0);
  const double expect1 = 100.0 * std::sqrt(2 * sum_h2 - 2 * lag1);
  EXPECT_NEAR(mean_sharpness(panned(256, 192, 12, 1, 8)), expect1, 0.05 * expect1);
  EXPECT_LT(expect1, expect);  // a slower pan changes the scene less from frame to frame
}

TEST(Sharpness, StaticPatternGivesOne) {
  const auto raw = panned(64, 48, 12, 2, 7);
  const double r = mean_sharpness(raw);
  EXPECT_GT(r, 10.0);  // a moving textured scene

  // A static fixed pattern (column stripes plus per-pixel offsets, ±hundreds of DN) added
  // or removed cancels in the differences.
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 300.f);
  Frame<float> pattern(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) pattern.view()(x, y) = g(rng) + (x % 3 == 0 ? 400.f : 0.f);
  std::vector<Frame<float>> plus, minus;
  for (const auto& f : raw) {
    Frame<float> p(64, 48), m(64, 48);
    for (std::size_t i = 0; i < f.pixels(); ++i) {
      p.data()[i] = f.data()[i] + pattern.data()[i];
      m.data()[i] = f.data()[i] - pattern.data()[i];
    }
    plus.push_back(std::move(p));
    minus.push_back(std::move(m));
  }
  EXPECT_NEAR(sharpness_ratio(mean_sharpness(plus), r), 1.0, 1e-5);
  EXPECT_NEAR(sharpness_ratio(mean_sharpness(minus), r), 1.0, 1e-5);
  // Whereas roughness, which cannot tell the pattern from the scene, sees it.
  EXPECT_GT(roughness(plus[5].view()), 1.5 * roughness(raw[5].view()));
}

TEST(Sharpness, BlurredSequenceFalls) {
  const auto raw = panned(64, 48, 12, 2, 11);
  std::vector<Frame<float>> blur3, blur5;
  for (const auto& f : raw) {
    Frame<float> b3(64, 48), b5(64, 48);
    box_mean(f.view(), b3.view(), 1);
    box_mean(f.view(), b5.view(), 2);
    blur3.push_back(std::move(b3));
    blur5.push_back(std::move(b5));
  }
  const double r = mean_sharpness(raw);
  const double k3 = sharpness_ratio(mean_sharpness(blur3), r);
  const double k5 = sharpness_ratio(mean_sharpness(blur5), r);
  EXPECT_LT(k3, 0.6);
  EXPECT_LT(k5, k3);  // more blur, less detail kept
  EXPECT_GT(k5, 0.0);
}

TEST(Sharpness, StreamingMatchesPairsAndReset) {
  const auto seq = panned(20, 20, 5, 1, 5);
  TemporalSharpness t(20, 20);
  EXPECT_TRUE(std::isnan(t.next(seq[0].view())));
  for (int k = 1; k < 5; ++k)
    EXPECT_EQ(t.next(seq[k].view()), temporal_sharpness(seq[k - 1].view(), seq[k].view()));
  t.reset();
  EXPECT_TRUE(std::isnan(t.next(seq[2].view())));
  EXPECT_EQ(t.next(seq[3].view()), temporal_sharpness(seq[2].view(), seq[3].view()));

  // A frame smaller than 17×17 has no interior: every pixel counts.
  const auto tiny = panned(6, 5, 2, 1, 9);
  EXPECT_GT(temporal_sharpness(tiny[0].view(), tiny[1].view()), 0.0);

  SequenceMetrics sm(20, 20);
  const FrameMetrics m0 = sm.next(nullptr, seq[0].view(), 0);
  const FrameMetrics m1 = sm.next(nullptr, seq[1].view(), 0);
  EXPECT_TRUE(std::isnan(m0.sharpness));
  EXPECT_EQ(m1.sharpness, temporal_sharpness(seq[0].view(), seq[1].view()));
  EXPECT_EQ(m1.roughness, roughness(seq[1].view()));
  EXPECT_TRUE(std::isnan(frame_metrics(nullptr, seq[1].view(), 0).sharpness));
}

TEST(Sharpness, SceneLeakOfIdentityPatternAndBlur) {
  const auto raw = panned(64, 48, 12, 2, 13);
  const double r = mean_sharpness(raw);
  std::mt19937 rng(8);
  std::normal_distribution<float> g(0.f, 300.f);
  Frame<float> pattern(64, 48);
  for (std::size_t i = 0; i < pattern.pixels(); ++i) pattern.data()[i] = g(rng);
  SceneLeak same(64, 48), fixed(64, 48), blurred(64, 48);
  double s_same = 0, s_fixed = 0, s_blur = 0;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    Frame<float> p(64, 48), b(64, 48);
    for (std::size_t i = 0; i < p.pixels(); ++i) p.data()[i] = raw[k].data()[i] - pattern.data()[i];
    box_mean(raw[k].view(), b.view(), 1);
    const double a = same.next(raw[k].view(), raw[k].view());
    const double f = fixed.next(raw[k].view(), p.view());
    const double c = blurred.next(raw[k].view(), b.view());
    if (k == 0) {
      EXPECT_TRUE(std::isnan(a) && std::isnan(f) && std::isnan(c));
      continue;
    }
    s_same += a;
    s_fixed += f;
    s_blur += c;
  }
  const double n = static_cast<double>(raw.size() - 1);
  EXPECT_EQ(s_same, 0.0);                          // the identity never changes its correction
  EXPECT_LT(s_fixed / n / r, 1e-5);                // a static pattern: only float rounding
  EXPECT_GT(sharpness_ratio(s_blur / n, r), 0.5);  // a blur's correction moves with the scene
  Frame<float> small(8, 8);
  EXPECT_THROW(same.next(raw[0].view(), small.view()), InvalidArgument);
}

TEST(Sharpness, BadArguments) {
  Frame<float> a = filled(8, 6, 1.f), b = filled(6, 8, 1.f);
  EXPECT_THROW(temporal_sharpness(a.view(), b.view()), InvalidArgument);
  EXPECT_THROW(TemporalSharpness(0, 5), InvalidArgument);
  TemporalSharpness t(8, 6);
  t.next(a.view());
  EXPECT_THROW(t.next(b.view()), InvalidArgument);
  EXPECT_TRUE(std::isnan(sharpness_ratio(1.0, 0.0)));
  EXPECT_TRUE(std::isnan(sharpness_ratio(std::nan(""), 2.0)));
  EXPECT_DOUBLE_EQ(sharpness_ratio(1.0, 4.0), 0.25);
}
