// SPDX-License-Identifier: Apache-2.0
// The bad-pixel stage every method shares: non-finite samples and mapped pixels learn nothing,
// take their output from valid neighbours and leave the rest of the frame as it would be; the
// refusal of calibrations with non-finite values and of windows wider than the frame.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/two_point.hpp"

using namespace irnuc;

namespace {

constexpr int kW = 40, kH = 32;

// A smooth scene panning at (0.9, 0.4) px/frame through a fixed pattern (σ_gain 4 %, σ_bias
// 200 DN) with 2 DN noise: 14-bit-like float frames.
struct Scene {
  std::vector<float> gain, bias;
  std::mt19937 rng{7};
  Scene() : gain(kW * kH), bias(kW * kH) {
    std::normal_distribution<float> g(1.0f, 0.04f), b(0.0f, 200.0f);
    for (auto& v : gain) v = g(rng);
    for (auto& v : bias) v = b(rng);
  }
  Frame<float> frame(int k) {
    std::normal_distribution<float> n(0.0f, 2.0f);
    Frame<float> f(kW, kH);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double u = x + 0.9 * k, v = y + 0.4 * k;
        const double s = 6000 + 2000 * std::sin(u / 7.0) * std::cos(v / 5.0) + 10 * u;
        const std::size_t i = static_cast<std::size_t>(y) * kW + x;
        f.data()[i] = static_cast<float>(gain[i] * s + bias[i]) + n(rng);
      }
    return f;
  }
};

Calibration flat_calibration() {
  Calibration c{Frame<float>(kW, kH), Frame<float>(kW, kH)};
  for (std::size_t i = 0; i < c.gain.pixels(); ++i) {
    c.gain.data()[i] = 1.0f + 0.001f * static_cast<float>(i % 7);
    c.offset.data()[i] = -3.0f * static_cast<float>(i % 5);
  }
  return c;
}

std::unique_ptr<Corrector> make(const MethodInfo& m, const Calibration& cal) {
  MethodContext ctx;
  ctx.calibration = &cal;
  ParamMap p;
  for (const auto& s : m.params)
    if (s.name == "threads") p["threads"] = 1;
  // gated-lms with its gate open on every frame, so every method learns at every pixel (the
  // test checks that the bad ones did not).
  if (m.name == "gated-lms") p["threshold"] = 0;
  return make_corrector(m.name, kW, kH, p, ctx);
}

bool all_finite(const Frame<float>& f) {
  for (std::size_t i = 0; i < f.pixels(); ++i)
    if (!std::isfinite(f.data()[i])) return false;
  return true;
}

// Mean of the valid 3×3 neighbours of (x, y) in `v` (`bad` marks the invalid ones).
float neighbour_mean(const Frame<float>& v, const std::vector<int>& bad, int x, int y) {
  double s = 0;
  int n = 0;
  for (int yy = std::max(0, y - 1); yy <= std::min(kH - 1, y + 1); ++yy)
    for (int xx = std::max(0, x - 1); xx <= std::min(kW - 1, x + 1); ++xx)
      if (!bad[static_cast<std::size_t>(yy) * kW + xx]) {
        s += v(xx, yy);
        ++n;
      }
  return static_cast<float>(s / n);
}

}  // namespace

// Run A sees NaN/Inf at three pixels of frame 6; run B sees, at those pixels, the value the
// stage fills in (the mean of the valid 3×3 neighbours). In that frame every other pixel's
// output is bit-identical, the bad pixels' state is what it was before the frame, and their
// output is the mean of their valid neighbours' outputs.
TEST(BadPixelStage, NonFiniteSamplesLearnNothingAndLeaveTheRestAsIs) {
  const Calibration cal = flat_calibration();
  for (const auto& m : methods()) {
    SCOPED_TRACE(m.name);
    auto a = make(m, cal), b = make(m, cal);
    Scene sa, sb;
    Frame<float> oa(kW, kH), ob(kW, kH);
    const std::vector<std::pair<int, int>> px = {{5, 5}, {6, 5}, {0, 31}};
    for (int k = 0; k < 8; ++k) {
      Frame<float> fa = sa.frame(k), fb = sb.frame(k);
      if (k < 6) {
        a->process(fa.view(), oa.view());
        b->process(fb.view(), ob.view());
        continue;
      }
      std::vector<int> bad(kW * kH, 0);
      if (k == 6) {
        fa(5, 5) = std::numeric_limits<float>::quiet_NaN();
        fa(6, 5) = std::numeric_limits<float>::infinity();
        fa(0, 31) = -std::numeric_limits<float>::infinity();
        for (auto [x, y] : px) bad[static_cast<std::size_t>(y) * kW + x] = 1;
        for (auto [x, y] : px) fb(x, y) = neighbour_mean(fb, bad, x, y);
      }
      // The state at the bad pixels before the frame.
      std::vector<float> before;
      const CorrectorState st = a->state();
      for (auto [x, y] : px)
        for (const ConstView<float>* v : {&st.gain, &st.bias, &st.p_gain, &st.p_bias})
          if (!v->empty()) before.push_back((*v)(x, y));
      a->process(fa.view(), oa.view());
      b->process(fb.view(), ob.view());
      ASSERT_TRUE(all_finite(oa)) << "frame " << k;
      if (k != 6) continue;
      EXPECT_EQ(a->last_bad_samples(), 3);
      EXPECT_EQ(b->last_bad_samples(), 0);
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
          if (!bad[static_cast<std::size_t>(y) * kW + x]) {
            ASSERT_EQ(oa(x, y), ob(x, y)) << "pixel " << x << "," << y;
          }
      for (auto [x, y] : px)
        EXPECT_NEAR(oa(x, y), neighbour_mean(oa, bad, x, y), 1e-3f * std::fabs(oa(x, y)))
            << x << "," << y;
      std::vector<float> after;
      const CorrectorState sa2 = a->state();
      for (auto [x, y] : px)
        for (const ConstView<float>* v : {&sa2.gain, &sa2.bias, &sa2.p_gain, &sa2.p_bias})
          if (!v->empty()) after.push_back((*v)(x, y));
      EXPECT_EQ(before, after);
      // B learnt at those pixels (else the comparison above proves nothing for stateful ones).
      // two-point learns nothing; structured learns nothing before min-pairs registered pairs
      // per estimate (its own test, Structured.BadPixelsKeepTheirGrain, covers this stage).
      if (m.name != "two-point" && m.name != "structured") {
        const CorrectorState sb2 = b->state();
        bool changed = false;
        std::size_t j = 0;
        for (auto [x, y] : px)
          for (const ConstView<float>* v : {&sb2.gain, &sb2.bias, &sb2.p_gain, &sb2.p_bias})
            if (!v->empty()) changed |= (*v)(x, y) != before[j++];
        EXPECT_TRUE(changed);
      }
    }
  }
}

// A NaN on the first frame, a NaN column, an all-NaN frame and Inf everywhere but one pixel:
// every method's output stays finite.
TEST(BadPixelStage, NoMethodEmitsNonFinite) {
  const Calibration cal = flat_calibration();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const auto& m : methods()) {
    SCOPED_TRACE(m.name);
    auto c = make(m, cal);
    Scene s;
    Frame<float> out(kW, kH);
    for (int k = 0; k < 40; ++k) {
      Frame<float> f = s.frame(k);
      if (k == 0) f(3, 4) = nan;
      if (k >= 5 && k < 15)
        for (int y = 0; y < kH; ++y) f(17, y) = nan;
      if (k == 20)
        for (std::size_t i = 0; i < f.pixels(); ++i) f.data()[i] = nan;
      if (k == 21)
        for (std::size_t i = 1; i < f.pixels(); ++i) f.data()[i] = (i % 2) ? inf : -inf;
      c->process(f.view(), out.view());
      ASSERT_TRUE(all_finite(out)) << "frame " << k;
      const CorrectorState st = c->state();
      for (const ConstView<float>* v : {&st.gain, &st.bias})
        for (int y = 0; y < v->height; ++y)
          for (int x = 0; x < v->width; ++x) ASSERT_TRUE(std::isfinite((*v)(x, y))) << k;
    }
  }
}

// A static map marks a hot pixel and a dead column: they are bad on every frame (u16 input
// too), and clearing the map brings them back.
TEST(BadPixelStage, StaticMap) {
  const Calibration cal = flat_calibration();
  for (const auto& m : methods()) {
    SCOPED_TRACE(m.name);
    auto c = make(m, cal);
    Frame<std::uint8_t> map(kW, kH);
    map(10, 10) = 1;
    for (int y = 0; y < kH; ++y) map(30, y) = 255;
    std::vector<int> bad(kW * kH, 0);
    for (std::size_t i = 0; i < map.pixels(); ++i) bad[i] = map.data()[i] != 0;
    c->set_bad_pixels(map.view());
    EXPECT_EQ(c->static_bad_pixels(), 1 + kH);
    Scene s;
    Frame<float> out(kW, kH);
    Frame<std::uint16_t> f16(kW, kH);
    for (int k = 0; k < 12; ++k) {
      Frame<float> f = s.frame(k);
      f(10, 10) = 16000;
      for (int y = 0; y < kH; ++y) f(30, y) = 0;
      for (std::size_t i = 0; i < f.pixels(); ++i)
        f16.data()[i] = static_cast<std::uint16_t>(std::clamp(f.data()[i], 0.0f, 65535.0f));
      if (k % 2)
        c->process(f.view(), out.view());
      else
        c->process(f16.view(), out.view());
      EXPECT_EQ(c->last_bad_samples(), 1 + kH);
      ASSERT_TRUE(all_finite(out));
      EXPECT_NEAR(out(10, 10), neighbour_mean(out, bad, 10, 10), 1e-3f * std::fabs(out(10, 10)));
      EXPECT_NEAR(out(30, 7), neighbour_mean(out, bad, 30, 7), 1e-3f * std::fabs(out(30, 7)));
    }
    c->set_bad_pixels({});
    EXPECT_EQ(c->static_bad_pixels(), 0);
    c->process(s.frame(12).view(), out.view());
    EXPECT_EQ(c->last_bad_samples(), 0);
    Frame<std::uint8_t> wrong(kW, kH - 1);
    EXPECT_THROW(c->set_bad_pixels(wrong.view()), InvalidArgument);
  }
}

TEST(BadPixelStage, CalibrationWithNonFiniteValuesIsRefused) {
  for (float v : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()})
    for (int plane = 0; plane < 2; ++plane) {
      Calibration cal = flat_calibration();
      (plane ? cal.offset : cal.gain)(3, 2) = v;
      MethodContext ctx;
      ctx.calibration = &cal;
      try {
        make_corrector("two-point", kW, kH, {}, ctx);
        FAIL() << "accepted a calibration holding " << v;
      } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("(3,2)"), std::string::npos) << e.what();
      }
    }
}

TEST(BadPixelStage, GivenWindowWiderThanTheFrameIsRefused) {
  for (const char* name : {"kalman", "kalman-dg", "kalman-robust"}) {
    SCOPED_TRACE(name);
    EXPECT_THROW(make_corrector(name, 64, 64, {{"mask", 127}}), InvalidArgument);
    EXPECT_THROW(make_corrector(name, 64, 20, {{"mask", 21}}), InvalidArgument);
    EXPECT_NO_THROW(make_corrector(name, 64, 21, {{"mask", 21}}));
    // A default window wider than a tiny frame is clipped, as the paper's window is.
    EXPECT_NO_THROW(make_corrector(name, 8, 6));
    try {
      make_corrector(name, 64, 64, {{"mask", 127}});
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("mask 127 is wider than the 64x64 frame"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(make_corrector("lms", 16, 12, {{"mask", 15}, {"four-neighbor", 0}}),
               InvalidArgument);
  EXPECT_THROW(make_corrector("gated-lms", 16, 12, {{"var-mask", 13}}), InvalidArgument);
  EXPECT_NO_THROW(make_corrector("gated-lms", 16, 12, {{"var-mask", 11}}));
}
