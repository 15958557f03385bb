// SPDX-License-Identifier: Apache-2.0
// The simulator against its model: reproducibility, gain/bias/noise statistics, quantisation,
// drift, scene sources, the ghost scenario and ghost excess.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "irnuc/error.hpp"
#include "irnuc/simulate.hpp"

using namespace irnuc;

namespace {

struct Moments {
  double mean = 0, sd = 0;
};

Moments moments(ConstView<float> v) {
  double s = 0, ss = 0;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) s += v(x, y);
  const double n = static_cast<double>(v.pixels());
  const double m = s / n;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) ss += (v(x, y) - m) * (v(x, y) - m);
  return {m, std::sqrt(ss / (n - 1))};
}

SimulationParams small(int w = 32, int h = 32, long long frames = 60) {
  SimulationParams p;
  p.width = w;
  p.height = h;
  p.frames = frames;
  return p;
}

// Zero nonuniformity and noise: raw is the rounded truth.
SimulationParams clean(SimulationParams p) {
  p.gain_sigma = 0;
  p.bias_sigma = 0;
  p.noise_sigma = 0;
  p.col_stripe_sigma = 0;
  p.row_stripe_sigma = 0;
  return p;
}

// FNV-1a over the little-endian bytes of a value (independent of the host's byte order).
std::uint64_t fnv(std::uint64_t h, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) h = (h ^ ((v >> (8 * i)) & 0xFF)) * 0x100000001B3ull;
  return h;
}

// Runs `frames` frames and hashes truth and raw.
std::uint64_t run_hash(const SimulationParams& p) {
  Simulator sim(p);
  Frame<float> t(p.width, p.height);
  Frame<std::uint16_t> r(p.width, p.height);
  std::uint64_t h = 0xCBF29CE484222325ull;
  while (sim.next(t.view(), r.view())) {
    for (std::size_t i = 0; i < t.pixels(); ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, &t.data()[i], sizeof bits);
      h = fnv(h, bits, 4);
      h = fnv(h, r.data()[i], 2);
    }
  }
  return h;
}

}  // namespace

TEST(Simulate, ResolvedDefaultsScaleWithBitsAndScenario) {
  const SimulationParams d = SimulationParams{}.resolved();
  EXPECT_EQ(d.width, 128);
  EXPECT_EQ(d.frames, 1500);
  EXPECT_EQ(*d.bias_sigma, 1000);
  EXPECT_EQ(*d.noise_sigma, 4);
  EXPECT_EQ(*d.col_stripe_sigma, 0);
  EXPECT_EQ(*d.drift_alpha, 1);
  EXPECT_EQ(*d.bias_ramp, 0);
  SimulationParams p;
  p.bits = 14;
  p.scenario = Scenario::stripes;
  const SimulationParams r = p.resolved();
  EXPECT_EQ(*r.bias_sigma, 250);
  EXPECT_EQ(*r.noise_sigma, 1);
  EXPECT_EQ(*r.col_stripe_sigma, 62.5);
  EXPECT_EQ(*r.row_stripe_sigma, 37.5);
  p.scenario = Scenario::drift;
  p.bias_sigma = 77;  // explicit values win
  const SimulationParams q = p.resolved();
  EXPECT_EQ(*q.bias_sigma, 77);
  EXPECT_EQ(*q.drift_alpha, 0.998);
  EXPECT_EQ(*q.drift_beta, 0.998);
  EXPECT_EQ(*q.bias_ramp, 0.125);
  EXPECT_EQ(working_low(16), 16384);
  EXPECT_EQ(working_low(14), 4096);
  EXPECT_NEAR(working_high(16), 45875.2, 1e-9);
  EXPECT_EQ(parse_scenario("ghost"), Scenario::ghost);
  EXPECT_STREQ(scenario_name(Scenario::drift), "drift");
  EXPECT_THROW(parse_scenario("spin"), InvalidArgument);
}

TEST(Simulate, ValidationNamesTheParameter) {
  auto expect_bad = [](SimulationParams p, const std::string& name) {
    try {
      Simulator sim(p);
      ADD_FAILURE() << name << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  // One bad value each, on top of small().
  using Edit = void (*)(SimulationParams&);
  const std::pair<const char*, Edit> one_bad[] = {
      {"width", [](SimulationParams& q) { q.width = 4; }},
      {"frames", [](SimulationParams& q) { q.frames = 0; }},
      {"bits", [](SimulationParams& q) { q.bits = 17; }},
      {"gain-sigma", [](SimulationParams& q) { q.gain_sigma = -0.1; }},
      {"bias-sigma",
       [](SimulationParams& q) { q.bias_sigma = std::numeric_limits<double>::quiet_NaN(); }},
      {"drift-alpha", [](SimulationParams& q) { q.drift_alpha = 1.5; }},
      {"noise-sigma", [](SimulationParams& q) { q.noise_sigma = -1; }},
      {"pan-speed", [](SimulationParams& q) { q.pan_speed = 100; }},
  };
  for (const auto& [name, edit] : one_bad) {
    SimulationParams q = small();
    edit(q);
    expect_bad(q, name);
  }
  SimulationParams p = small(32, 32, 500);
  p.scenario = Scenario::ghost;  // leave (700) is past the last frame
  expect_bad(p, "ghost-leave");
  p.ghost_stare_start = 100;
  p.ghost_leave = 200;
  p.ghost_resume = 150;
  expect_bad(p, "ghost-resume");
  p = small();
  p.scenario = Scenario::ghost;
  p.ghost_stare_start = 10;
  p.ghost_leave = 20;
  p.ghost_resume = 30;
  EXPECT_THROW(Simulator(p, SceneSource::external), InvalidArgument);
  EXPECT_NO_THROW(Simulator{p});
}

TEST(Simulate, SameSeedSameFramesDifferentSeedDifferent) {
  SimulationParams p = small(24, 20, 40);
  p.scenario = Scenario::drift;
  const std::uint64_t a = run_hash(p), b = run_hash(p);
  EXPECT_EQ(a, b);
  p.seed = 2;
  EXPECT_NE(run_hash(p), a);
}

// Regression guard on the exact output (the random streams, the normal sampler, the scene and
// the quantisation). It may only change on purpose, together with this constant.
TEST(Simulate, GoldenOutput) {
  SimulationParams p = small(16, 16, 5);
  p.scenario = Scenario::drift;
  EXPECT_EQ(run_hash(p), 15146339706552182804ull);
}

TEST(Simulate, GainBiasNoiseStatisticsMatchTheModel) {
  SimulationParams p = small(64, 64, 3);
  p.gain_sigma = 0.08;
  p.bias_sigma = 1000;
  p.noise_sigma = 4;
  Simulator sim(p);
  const Moments g = moments(sim.gain()), b = moments(sim.bias());
  const double n = 64.0 * 64;
  EXPECT_NEAR(g.mean, 1.0, 4 * 0.08 / std::sqrt(n));
  EXPECT_NEAR(g.sd, 0.08, 0.08 * 0.05);
  EXPECT_NEAR(b.mean, 0.0, 4 * 1000 / std::sqrt(n));
  EXPECT_NEAR(b.sd, 1000, 1000 * 0.05);

  // Residual of raw around A·T + B: temporal noise plus the rounding (variance 1/12).
  Frame<float> t(64, 64);
  Frame<std::uint16_t> r(64, 64);
  double ss = 0, s = 0;
  long long count = 0;
  while (sim.next(t.view(), r.view()))
    for (std::size_t i = 0; i < t.pixels(); ++i) {
      const double e = r.data()[i] -
                       (static_cast<double>(sim.gain().data[i]) * t.data()[i] + sim.bias().data[i]);
      s += e;
      ss += e * e;
      ++count;
    }
  const double nd = static_cast<double>(count);
  const double mean = s / nd, sd = std::sqrt(ss / nd - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(sd, std::sqrt(16 + 1.0 / 12), 0.1);
}

// Without temporal noise, raw is exactly the rounded, clipped A·T + B from the exposed views.
TEST(Simulate, RawIsQuantisedModelWithoutNoise) {
  SimulationParams p = small(32, 24, 10);
  p.noise_sigma = 0;
  p.scenario = Scenario::stripes;
  Simulator sim(p);
  Frame<float> t(32, 24);
  Frame<std::uint16_t> r(32, 24);
  while (sim.next(t.view(), r.view()))
    for (std::size_t i = 0; i < t.pixels(); ++i) {
      double v = std::floor(static_cast<double>(sim.gain().data[i]) * t.data()[i] +
                            sim.bias().data[i] + 0.5);
      v = std::clamp(v, 0.0, 65535.0);
      ASSERT_EQ(r.data()[i], static_cast<std::uint16_t>(v)) << "pixel " << i;
    }
}

TEST(Simulate, NoNonuniformityGivesRoundedTruth) {
  for (int bits : {14, 16}) {
    SimulationParams p = clean(small(32, 32, 20));
    p.bits = bits;
    Simulator sim(p);
    Frame<float> t(32, 32);
    Frame<std::uint16_t> r(32, 32);
    while (sim.next(t.view(), r.view()))
      for (std::size_t i = 0; i < t.pixels(); ++i)
        ASSERT_EQ(r.data()[i], static_cast<std::uint16_t>(std::floor(t.data()[i] + 0.5)));
    EXPECT_EQ(sim.gain().data[0], 1.0f);
    EXPECT_EQ(sim.bias().data[5], 0.0f);
  }
}

TEST(Simulate, QuantisationClipsToBitDepth) {
  for (int bits : {14, 16}) {
    SimulationParams p = small(32, 32, 2);
    p.bits = bits;
    p.bias_sigma = std::ldexp(1.0, bits) / 2;  // far beyond the working range either way
    Simulator sim(p);
    EXPECT_EQ(sim.max_value(), (1 << bits) - 1);
    Frame<float> t(32, 32);
    Frame<std::uint16_t> r(32, 32);
    ASSERT_TRUE(sim.next(t.view(), r.view()));
    int lo = 0, hi = 0;
    for (std::size_t i = 0; i < r.pixels(); ++i) {
      ASSERT_LE(r.data()[i], sim.max_value());
      lo += r.data()[i] == 0;
      hi += r.data()[i] == sim.max_value();
    }
    EXPECT_GT(lo, 10);
    EXPECT_GT(hi, 10);
  }
}

TEST(Simulate, NextReturnsFalseAfterFramesAndChecksShapes) {
  Simulator sim(small(16, 16, 3));
  Frame<float> t(16, 16), bad(16, 15);
  Frame<std::uint16_t> r(16, 16);
  EXPECT_THROW(sim.next(bad.view(), r.view()), InvalidArgument);
  EXPECT_THROW(sim.corrupt(t.view(), r.view()), InvalidArgument);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(sim.next(t.view(), r.view()));
  EXPECT_EQ(sim.frame_index(), 3);
  EXPECT_FALSE(sim.next(t.view(), r.view()));
}

// Gauss–Markov drift with α = β = 0.9: the gain of each pixel wanders with the stationary std
// σ_A (over time and over pixels), one-step correlation ≈ α, long lags decorrelated; without
// drift nothing changes.
TEST(Simulate, GaussMarkovDriftKeepsStationaryStd) {
  SimulationParams p = small(32, 32, 400);
  p.gain_sigma = 0.05;
  p.bias_sigma = 200;
  p.drift_alpha = 0.9;
  p.drift_beta = 0.9;
  Simulator sim(p);
  const std::size_t n = 32 * 32;
  Frame<float> t(32, 32);
  Frame<std::uint16_t> r(32, 32);
  std::vector<double> g0(n), g1(n), sum(n, 0.0), sum2(n, 0.0);
  double c1 = 0, c100 = 0;
  int frames = 0;
  while (sim.next(t.view(), r.view())) {
    const long long k = sim.frame_index() - 1;
    for (std::size_t i = 0; i < n; ++i) {
      const double a = sim.gain().data[i] - 1.0;
      if (k == 0) g0[i] = a;
      if (k == 1) c1 += g0[i] * a;
      if (k == 100) c100 += g0[i] * a;
      sum[i] += a;
      sum2[i] += a * a;
    }
    ++frames;
  }
  double temporal_var = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = sum[i] / frames;
    temporal_var += sum2[i] / frames - m * m;
  }
  temporal_var /= n;
  // Over 400 frames with correlation time 10 the per-pixel sample variance is σ² within a few %.
  EXPECT_NEAR(std::sqrt(temporal_var), 0.05, 0.05 * 0.06);
  EXPECT_NEAR(moments(sim.gain()).sd, 0.05, 0.05 * 0.08);
  EXPECT_NEAR(moments(sim.bias()).sd, 200, 200 * 0.08);
  EXPECT_NEAR(c1 / n / (0.05 * 0.05), 0.9, 0.08);
  EXPECT_NEAR(c100 / n / (0.05 * 0.05), 0.0, 0.15);

  SimulationParams q = small(16, 16, 30);
  Simulator still(q);
  const std::vector<float> before(still.gain().data, still.gain().data + 256);
  Frame<float> t2(16, 16);
  Frame<std::uint16_t> r2(16, 16);
  while (still.next(t2.view(), r2.view())) {
  }
  for (std::size_t i = 0; i < 256; ++i) ASSERT_EQ(still.gain().data[i], before[i]);
}

// The drift scenario's global bias ramp: with no per-pixel bias the bias is exactly k·ramp.
TEST(Simulate, DriftScenarioBiasRamp) {
  SimulationParams p = small(16, 16, 50);
  p.scenario = Scenario::drift;
  p.bias_sigma = 0;
  Simulator sim(p);
  EXPECT_EQ(*sim.params().bias_ramp, 0.5);
  Frame<float> t(16, 16);
  Frame<std::uint16_t> r(16, 16);
  while (sim.next(t.view(), r.view())) {
    const double k = static_cast<double>(sim.frame_index() - 1);
    ASSERT_FLOAT_EQ(sim.bias().data[17], static_cast<float>(0.5 * k));
  }
}

// Stripes are separable: bias(x, y) = col(x) + row(y) with the configured stds.
TEST(Simulate, StripesAreColumnPlusRow) {
  SimulationParams p = small(128, 128, 1);
  p.scenario = Scenario::stripes;
  p.bias_sigma = 0;
  Simulator sim(p);
  const ConstView<float> b = sim.bias();
  double max_dev = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      max_dev =
          std::max(max_dev, std::fabs(static_cast<double>(b(x, y)) - b(x, 0) - b(0, y) + b(0, 0)));
  EXPECT_LT(max_dev, 0.01);
  EXPECT_NEAR(moments(ConstView<float>(b.data, 128, 1, b.stride)).sd, 250, 250 * 0.2);
  EXPECT_NEAR(moments(ConstView<float>(b.data, 1, 128, b.stride)).sd, 150, 150 * 0.2);
}

TEST(Simulate, SyntheticSceneMovesAndSpreads) {
  SimulationParams p = clean(small(48, 40, 120));
  Simulator sim(p);
  Frame<float> t(48, 40), prev(48, 40);
  Frame<std::uint16_t> r(48, 40);
  const double lo = working_low(16), hi = working_high(16);
  double x0 = sim.camera_x(), y0 = sim.camera_y(), travelled = 0;
  int k = 0;
  while (sim.next(t.view(), r.view())) {
    const Moments m = moments(t.view());
    EXPECT_GT(m.sd, 0.03 * (hi - lo)) << "frame " << k;
    double diff = 0;
    for (std::size_t i = 0; i < t.pixels(); ++i) {
      ASSERT_GE(t.data()[i], lo - 0.01);
      ASSERT_LE(t.data()[i], hi + 0.01);
      diff = std::max(diff, std::fabs(static_cast<double>(t.data()[i]) - prev.data()[i]));
    }
    if (k >= 10) {
      EXPECT_GT(diff, 1.0) << "frame " << k << " equals the previous one";
    }
    travelled += std::hypot(sim.camera_x() - x0, sim.camera_y() - y0);
    x0 = sim.camera_x();
    y0 = sim.camera_y();
    prev = t.clone();
    ++k;
  }
  EXPECT_GT(travelled, 20);  // pixels of camera path over 120 frames
}

// The image source: frame 0 is the rescaled image region at the camera's integer start; the
// rescaling maps the image's min/max to the working range.
TEST(Simulate, ImageSourceReproducesRegionAtFirstFrame) {
  const int iw = 70, ih = 50;
  Frame<float> img(iw, ih);
  for (int y = 0; y < ih; ++y)
    for (int x = 0; x < iw; ++x) img(x, y) = static_cast<float>((x * 7 + y * 13) % 50 + 0.25 * x);
  double mn = 1e30, mx = -1e30;
  for (std::size_t i = 0; i < img.pixels(); ++i) {
    mn = std::min<double>(mn, img.data()[i]);
    mx = std::max<double>(mx, img.data()[i]);
  }
  SimulationParams p = clean(small(32, 24, 30));
  p.bits = 14;
  Simulator sim(p, SceneSource::image, img.view());
  const double lo = working_low(14), hi = working_high(14);
  Frame<float> t(32, 24);
  Frame<std::uint16_t> r(32, 24);
  ASSERT_TRUE(sim.next(t.view(), r.view()));
  const double cx = sim.camera_x(), cy = sim.camera_y();
  ASSERT_EQ(cx, std::floor(cx));
  ASSERT_EQ(cy, std::floor(cy));
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 32; ++x) {
      const double want = lo + (img(static_cast<int>(cx) + x, static_cast<int>(cy) + y) - mn) *
                                   ((hi - lo) / (mx - mn));
      ASSERT_NEAR(t(x, y), want, 1e-3) << x << "," << y;
    }
  bool moved = false;
  while (sim.next(t.view(), r.view())) moved |= sim.camera_x() != cx || sim.camera_y() != cy;
  EXPECT_TRUE(moved);

  EXPECT_THROW(Simulator(p, SceneSource::image), InvalidArgument);  // no image
  EXPECT_THROW(Simulator(p, SceneSource::synthetic, img.view()), InvalidArgument);
  Frame<float> tiny(20, 20);
  EXPECT_THROW(Simulator(p, SceneSource::image, tiny.view()), InvalidArgument);
}

// The external source corrupts the caller's frames as they are.
TEST(Simulate, ExternalSourceUsesTruthAsIs) {
  SimulationParams p = clean(small(16, 12, 2));
  Simulator sim(p, SceneSource::external);
  Frame<float> t(16, 12), dummy(16, 12);
  Frame<std::uint16_t> r(16, 12);
  for (std::size_t i = 0; i < t.pixels(); ++i) t.data()[i] = 100.4f + static_cast<float>(i);
  EXPECT_THROW(sim.next(dummy.view(), r.view()), InvalidArgument);
  ASSERT_TRUE(sim.corrupt(t.view(), r.view()));
  for (std::size_t i = 0; i < t.pixels(); ++i) ASSERT_EQ(r.data()[i], 100 + i);
  t.data()[3] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(sim.corrupt(t.view(), r.view()), DataError);
  t.data()[3] = 0;
  EXPECT_TRUE(sim.corrupt(t.view(), r.view()));
  EXPECT_FALSE(sim.corrupt(t.view(), r.view()));
}

TEST(Simulate, FpnTemplateIsAddedWithoutItsMean) {
  SimulationParams p = clean(small(8, 8, 1));
  p.fpn_template_scale = 2;
  Frame<float> tmpl(8, 8);
  for (std::size_t i = 0; i < tmpl.pixels(); ++i) tmpl.data()[i] = 50 + static_cast<float>(i % 5);
  double mean = 0;
  for (std::size_t i = 0; i < tmpl.pixels(); ++i) mean += tmpl.data()[i];
  mean /= 64;
  Simulator sim(p, SceneSource::synthetic, {}, tmpl.view());
  for (std::size_t i = 0; i < 64; ++i)
    ASSERT_NEAR(sim.bias().data[i], 2 * (tmpl.data()[i] - mean), 1e-4);
  Frame<float> wrong(8, 9);
  EXPECT_THROW(Simulator(p, SceneSource::synthetic, {}, wrong.view()), InvalidArgument);
}

// Ghost: the camera pans, stares over [stare, resume); the object fills its mask in the truth
// over [stare, leave) and is gone after; outside the object the staring frames are identical.
TEST(Simulate, GhostScenarioRegionAndTiming) {
  SimulationParams p = clean(small(40, 40, 80));
  p.scenario = Scenario::ghost;
  p.ghost_stare_start = 20;
  p.ghost_leave = 40;
  p.ghost_resume = 55;
  Simulator sim(p);
  ASSERT_NE(sim.ghost(), nullptr);
  const GhostInfo& g = *sim.ghost();
  EXPECT_EQ(g.stare_start, 20);
  EXPECT_EQ(g.leave, 40);
  EXPECT_EQ(g.resume, 55);
  EXPECT_EQ(g.value, working_high(16));
  ASSERT_EQ(g.mask.width, 40);
  int inside = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      if (g.mask(x, y)) {
        ++inside;
        EXPECT_TRUE(x >= g.x && x < g.x + g.width && y >= g.y && y < g.y + g.height);
      }
  EXPECT_GT(inside, 30);
  EXPECT_LT(inside, 40 * 40 / 4);

  Frame<float> t(40, 40), prev(40, 40);
  Frame<std::uint16_t> r(40, 40);
  double stare_x = 0, stare_y = 0;
  for (long long k = 0; sim.next(t.view(), r.view()); ++k) {
    int on = 0, same_outside = 1;
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        if (g.mask(x, y))
          on += t(x, y) == static_cast<float>(g.value);
        else if (t(x, y) != prev(x, y))
          same_outside = 0;
      }
    if (k >= 20 && k < 40) {
      EXPECT_EQ(on, inside) << "frame " << k;
    } else {
      EXPECT_LT(on, inside / 10) << "frame " << k;
    }
    if (k == 20) {
      stare_x = sim.camera_x();
      stare_y = sim.camera_y();
    }
    if (k > 20 && k < 55) {
      EXPECT_EQ(sim.camera_x(), stare_x);
      EXPECT_EQ(sim.camera_y(), stare_y);
      EXPECT_EQ(same_outside, 1) << "frame " << k;
    }
    prev = t.clone();
  }
  EXPECT_NE(sim.camera_x() + sim.camera_y(), stare_x + stare_y);  // panning again

  SimulationParams q = small();
  EXPECT_EQ(Simulator(q).ghost(), nullptr);
}

// region_abs_error: mask covers pixels 1 and 2 of a 2×2 with |errors| 1 and 3 → 2.
// ghost_excess: errors 1 everywhere except 4 over [leave, leave+50) → 3.
TEST(Simulate, RegionErrorAndGhostExcess) {
  Frame<float> t(2, 2), c(2, 2);
  Frame<std::uint8_t> m(2, 2);
  c.data()[0] = 100;  // outside the mask
  c.data()[1] = -1;
  c.data()[2] = 3;
  m.data()[1] = m.data()[2] = 1;
  EXPECT_DOUBLE_EQ(region_abs_error(t.view(), c.view(), m.view()), 2.0);
  EXPECT_TRUE(std::isnan(region_abs_error(t.view(), c.view(), Frame<std::uint8_t>(2, 2).view())));
  Frame<std::uint8_t> m3(3, 2);
  EXPECT_THROW(region_abs_error(t.view(), c.view(), m3.view()), InvalidArgument);

  GhostInfo g{300, 700, 800, 0, 0, 1, 1, 0, {}};
  std::vector<double> err(900, 1.0);
  for (int k = 700; k < 750; ++k) err[k] = 4.0;
  EXPECT_DOUBLE_EQ(ghost_excess(err, g), 3.0);
  EXPECT_DOUBLE_EQ(ghost_excess(err, g, 100), 0.5 * 3.0);  // half of [700, 800) is raised
  std::vector<double> short_err(720, 1.0);
  short_err[710] = 21;
  EXPECT_DOUBLE_EQ(ghost_excess(short_err, g), 1.0);  // clipped to [700, 720)
  EXPECT_THROW(ghost_excess(std::vector<double>(650, 1.0), g), InvalidArgument);
  EXPECT_THROW(ghost_excess(err, g, 0), InvalidArgument);
}

// ---- Motion profiles ----

namespace {

struct Track {
  std::vector<double> x, y, scale;
  std::vector<Frame<float>> truth;
  std::vector<Frame<std::uint8_t>> objects;
};

Track track(const SimulationParams& p, bool keep_frames = false) {
  Simulator sim(p);
  Frame<float> t(p.width, p.height);
  Frame<std::uint16_t> r(p.width, p.height);
  Track tr;
  while (sim.next(t.view(), r.view())) {
    tr.x.push_back(sim.camera_x());
    tr.y.push_back(sim.camera_y());
    tr.scale.push_back(sim.camera_scale());
    if (keep_frames) {
      tr.truth.push_back(t.clone());
      Frame<std::uint8_t> m(p.width, p.height);
      const ConstView<std::uint8_t> om = sim.object_mask();
      if (!om.empty())
        for (int yy = 0; yy < p.height; ++yy)
          for (int xx = 0; xx < p.width; ++xx) m(xx, yy) = om(xx, yy);
      tr.objects.push_back(std::move(m));
    }
  }
  return tr;
}

SimulationParams moving(Motion m, long long frames, int w = 32, int h = 24) {
  SimulationParams p = small(w, h, frames);
  p.motion = m;
  return p;
}

}  // namespace

TEST(SimulateMotion, NamesParseAndPanIsTheDefault) {
  EXPECT_EQ(SimulationParams{}.motion, Motion::pan);
  for (const char* n : {"pan", "slow", "stopgo", "jitter", "zoom", "still"})
    EXPECT_STREQ(motion_name(parse_motion(n)), n);
  try {
    parse_motion("orbit");
    ADD_FAILURE() << "orbit accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("stopgo"), std::string::npos) << e.what();
  }
  EXPECT_EQ(*SimulationParams{}.resolved().objects, 0);
  SimulationParams s;
  s.motion = Motion::still;
  EXPECT_EQ(*s.resolved().objects, 4);
}

TEST(SimulateMotion, ValidationNamesTheParameterAndRefusesNonsense) {
  auto expect_bad = [](SimulationParams p, const std::string& name,
                       SceneSource src = SceneSource::synthetic) {
    try {
      Simulator sim(p, src);
      ADD_FAILURE() << name << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  SimulationParams p = moving(Motion::stopgo, 50);
  p.stop_frames = 0;
  expect_bad(p, "stop-frames");
  p = moving(Motion::stopgo, 50);
  p.go_frames = 2;
  expect_bad(p, "go-frames");
  p = moving(Motion::jitter, 50);
  p.jitter_amplitude = -1;
  expect_bad(p, "jitter-amplitude");
  p = moving(Motion::zoom, 50);
  p.zoom_rate = 0.2;
  expect_bad(p, "zoom-rate");
  p = moving(Motion::zoom, 1500);
  p.zoom_rate = 0.02;  // 31× at the end
  expect_bad(p, "zoom-rate");
  p = moving(Motion::still, 50);
  p.objects = 65;
  expect_bad(p, "objects");
  p = moving(Motion::pan, 50);
  p.objects = 2;  // objects need a fixed camera
  expect_bad(p, "motion = still");
  p = moving(Motion::slow, 60);
  p.scenario = Scenario::ghost;
  p.ghost_stare_start = 10;
  p.ghost_leave = 20;
  p.ghost_resume = 30;
  expect_bad(p, "ghost");
  expect_bad(moving(Motion::jitter, 5), "external", SceneSource::external);
  // An image the size of the frame is fine for a fixed view, not for a moving one.
  Frame<float> img(32, 24);
  for (std::size_t i = 0; i < img.pixels(); ++i) img.data()[i] = static_cast<float>(i % 37);
  EXPECT_NO_THROW(Simulator(moving(Motion::zoom, 5), SceneSource::image, img.view()));
  EXPECT_NO_THROW(Simulator(moving(Motion::still, 5), SceneSource::image, img.view()));
  EXPECT_THROW(Simulator(moving(Motion::slow, 5), SceneSource::image, img.view()), InvalidArgument);
}

// The default must stay today's pan; the other profiles share the world and the detector.
TEST(SimulateMotion, ProfilesShareWorldAndDetector) {
  SimulationParams a = small(16, 16, 5);
  a.scenario = Scenario::drift;
  SimulationParams b = a;
  b.motion = Motion::pan;
  EXPECT_EQ(run_hash(a), run_hash(b));
  for (Motion m : {Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still}) {
    SimulationParams q = small(24, 24, 1);
    q.motion = m;
    q.objects = 0;
    Simulator s0(small(24, 24, 1)), s1(q);
    Frame<float> t0(24, 24), t1(24, 24);
    Frame<std::uint16_t> r0(24, 24), r1(24, 24);
    ASSERT_TRUE(s0.next(t0.view(), r0.view()));
    ASSERT_TRUE(s1.next(t1.view(), r1.view()));
    // Frame 0 is at the same integer start under every profile.
    for (std::size_t i = 0; i < t0.pixels(); ++i) {
      ASSERT_EQ(t0.data()[i], t1.data()[i]) << motion_name(m) << " pixel " << i;
      ASSERT_EQ(r0.data()[i], r1.data()[i]) << motion_name(m) << " pixel " << i;
    }
  }
}

TEST(SimulateMotion, SlowNeverExceedsAQuarterPixelPerFrame) {
  for (std::uint64_t seed : {1, 2, 3}) {
    SimulationParams p = moving(Motion::slow, 600);
    p.seed = seed;
    const Track t = track(p);
    double vmax = 0, travelled = 0;
    for (std::size_t k = 1; k < t.x.size(); ++k) {
      const double v = std::hypot(t.x[k] - t.x[k - 1], t.y[k] - t.y[k - 1]);
      vmax = std::max(vmax, v);
      travelled += v;
    }
    EXPECT_LE(vmax, 0.25) << "seed " << seed;
    EXPECT_GT(vmax, 0.05) << "seed " << seed;  // it does move
    EXPECT_GT(travelled, 10) << "seed " << seed;
  }
  // pan is faster than slow on the same seed
  const Track fast = track(moving(Motion::pan, 600));
  double vmax = 0;
  for (std::size_t k = 1; k < fast.x.size(); ++k)
    vmax = std::max(vmax, std::hypot(fast.x[k] - fast.x[k - 1], fast.y[k] - fast.y[k - 1]));
  EXPECT_GT(vmax, 0.25);
}

TEST(SimulateMotion, StopGoHasExactlyStillRunsAndMovingRuns) {
  SimulationParams p = moving(Motion::stopgo, 600);
  p.stop_frames = 60;
  p.go_frames = 40;
  const Track t = track(p, true);
  for (long long k = 1; k < 600; ++k) {
    const long long r = k % 100;
    const bool same = t.x[k] == t.x[k - 1] && t.y[k] == t.y[k - 1];
    if (r < 60) {
      ASSERT_TRUE(same) << "frame " << k << " should be still";
      // the truth of a still frame is bit-identical to the previous one
      ASSERT_EQ(0, std::memcmp(t.truth[k].data(), t.truth[k - 1].data(),
                               t.truth[k].pixels() * sizeof(float)))
          << "frame " << k;
    }
  }
  // Every moving run really moves: most of its 40 frames change position, by a few pixels in all.
  for (long long c = 0; c < 6; ++c) {
    int changed = 0;
    double dist = 0;
    for (long long k = c * 100 + 60; k < c * 100 + 100; ++k) {
      const double d = std::hypot(t.x[k] - t.x[k - 1], t.y[k] - t.y[k - 1]);
      changed += d > 0;
      dist += d;
      EXPECT_LE(d, 1.5) << "frame " << k;  // speed ≤ pan_speed per axis
    }
    EXPECT_GE(changed, 36) << "cycle " << c;
    EXPECT_GT(dist, 1.0) << "cycle " << c;
  }
}

TEST(SimulateMotion, JitterStaysWithinItsAmplitudeOfTheCentre) {
  SimulationParams p = moving(Motion::jitter, 400);
  const Track t = track(p);
  const double x0 = t.x[0], y0 = t.y[0];
  EXPECT_EQ(x0, std::floor(x0));
  double rmax = 0, steps = 0;
  int moved = 0;
  for (std::size_t k = 1; k < t.x.size(); ++k) {
    rmax = std::max(rmax, std::hypot(t.x[k] - x0, t.y[k] - y0));
    const double d = std::hypot(t.x[k] - t.x[k - 1], t.y[k] - t.y[k - 1]);
    steps += d;
    moved += d > 0;
  }
  EXPECT_LE(rmax, 1.5 + 1e-9);
  EXPECT_GT(rmax, 0.5);  // it does shake, by around a pixel
  EXPECT_GT(moved, 390);
  EXPECT_LT(steps / 399, 1.0);  // sub-pixel per frame on average
  p.jitter_amplitude = 0;
  const Track z = track(p);
  for (std::size_t k = 0; k < z.x.size(); ++k) ASSERT_EQ(z.x[k], x0);
}

TEST(SimulateMotion, ZoomScaleGrowsMonotonicallyAboutTheCentre) {
  SimulationParams p = clean(moving(Motion::zoom, 200, 40, 30));
  p.zoom_rate = 0.005;
  const Track t = track(p, true);
  EXPECT_EQ(t.scale[0], 1.0);
  for (std::size_t k = 1; k < t.scale.size(); ++k) {
    ASSERT_GT(t.scale[k], t.scale[k - 1]) << "frame " << k;
    // The magnified window shrinks about the frame centre.
    ASSERT_GT(t.x[k], t.x[k - 1]);
    ASSERT_NEAR(t.x[k] + 20 / t.scale[k], t.x[0] + 20, 1e-9);
    ASSERT_NEAR(t.y[k] + 15 / t.scale[k], t.y[0] + 15, 1e-9);
  }
  EXPECT_NEAR(t.scale.back(), 1 + 0.005 * 199, 1e-12);
  // Magnified: neighbouring truth pixels get more alike (the scene spreads out).
  auto grad = [](const Frame<float>& f) {
    double g = 0;
    for (int y = 0; y < f.height(); ++y)
      for (int x = 1; x < f.width(); ++x) g += std::fabs(f(x, y) - f(x - 1, y));
    return g;
  };
  EXPECT_LT(grad(t.truth.back()), 0.75 * grad(t.truth.front()));
  // The centre pixel stays (nearly) the same scene point.
  EXPECT_NEAR(t.truth.back()(20, 15), t.truth.front()(20, 15),
              0.05 * (working_high(16) - working_low(16)));
}

TEST(SimulateMotion, StillObjectsCrossAFixedBackground) {
  SimulationParams p = clean(moving(Motion::still, 300, 64, 48));
  p.objects = 3;
  const Track t = track(p, true);
  long long touched = 0, crossing_frames = 0;
  std::vector<int> ever(64 * 48, 0);
  for (std::size_t k = 0; k < t.x.size(); ++k) {
    ASSERT_EQ(t.x[k], t.x[0]);
    ASSERT_EQ(t.y[k], t.y[0]);
    int on = 0;
    for (std::size_t i = 0; i < t.truth[k].pixels(); ++i) {
      on += t.objects[k].data()[i];
      ever[i] |= t.objects[k].data()[i];
      if (k > 0 && !t.objects[k].data()[i] && !t.objects[k - 1].data()[i]) {
        ASSERT_EQ(t.truth[k].data()[i], t.truth[k - 1].data()[i])
            << "frame " << k << " pixel " << i << " changed outside the objects";
      }
    }
    touched += on;
    crossing_frames += on > 0;
    if (k > 0 && on > 0) {
      bool differs = false;
      for (std::size_t i = 0; i < t.truth[k].pixels() && !differs; ++i)
        differs = t.truth[k].data()[i] != t.truth[k - 1].data()[i];
      EXPECT_TRUE(differs) << "frame " << k;
    }
  }
  EXPECT_GT(crossing_frames, 100);  // objects are in view much of the time
  long long swept = 0;
  for (int v : ever) swept += v;
  EXPECT_GT(swept, 64 * 48 / 10);  // and they cross: they sweep a good part of the frame
  EXPECT_LT(swept, 64 * 48);       // leaving some background never covered
  // Warm and cold objects of plausible contrast: some pixel reaches far above or below the
  // background's local value.
  double maxdev = 0;
  for (std::size_t k = 1; k < t.x.size(); ++k)
    for (std::size_t i = 0; i < t.truth[k].pixels(); ++i)
      if (t.objects[k].data()[i])
        maxdev = std::max(
            maxdev, std::fabs(static_cast<double>(t.truth[k].data()[i]) - t.truth[0].data()[i]));
  EXPECT_GT(maxdev, 0.2 * (working_high(16) - working_low(16)));

  // Without objects the still camera gives the same truth every frame.
  p.objects = 0;
  const Track s = track(p, true);
  for (std::size_t k = 1; k < s.truth.size(); ++k)
    ASSERT_EQ(
        0, std::memcmp(s.truth[k].data(), s.truth[0].data(), s.truth[0].pixels() * sizeof(float)));
}

TEST(SimulateMotion, EveryProfileIsReproducibleBySeed) {
  for (Motion m : {Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still}) {
    SimulationParams p = small(24, 20, 40);
    p.motion = m;
    p.stop_frames = 10;
    p.go_frames = 10;
    const std::uint64_t a = run_hash(p), b = run_hash(p);
    EXPECT_EQ(a, b) << motion_name(m);
    p.seed = 9;
    EXPECT_NE(run_hash(p), a) << motion_name(m);
  }
}
