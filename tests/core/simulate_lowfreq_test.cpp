// SPDX-License-Identifier: Apache-2.0
// The simulator's low-frequency pattern (shading, bands) and the pattern-free null test against
// known answers: exact std, correlation length, separability, seeds, truth + noise.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "irnuc/error.hpp"
#include "irnuc/simulate.hpp"
#include "test_sequences.hpp"

using namespace irnuc;

namespace {

// Only the low-frequency pattern: no per-pixel gain/bias, stripes or noise.
SimulationParams lf_only(int w, int h) { return test::sim14(w, h, 3, 0, 0, 0); }

std::vector<double> plane(ConstView<float> v) {
  std::vector<double> out;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) out.push_back(v(x, y));
  return out;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double std_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size()));
}

// Normalised horizontal autocorrelation of a w×h plane at lag `lag` (mean over rows).
double autocorr_x(const std::vector<double>& v, int w, int h, int lag) {
  const double m = mean_of(v);
  double num = 0, den = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x + lag < w; ++x) {
      const double a = v[static_cast<std::size_t>(y) * w + x] - m;
      const double b = v[static_cast<std::size_t>(y) * w + x + lag] - m;
      num += a * b;
      den += 0.5 * (a * a + b * b);
    }
  return num / den;
}

// First lag at which the autocorrelation falls below 1/2.
int half_lag(const std::vector<double>& v, int w, int h) {
  for (int lag = 1; lag < w; ++lag)
    if (autocorr_x(v, w, h, lag) < 0.5) return lag;
  return w;
}

Frame<float> bias_of(const SimulationParams& p) {
  Simulator sim(p);
  Frame<float> t(p.width, p.height);
  Frame<std::uint16_t> r(p.width, p.height);
  EXPECT_TRUE(sim.next(t.view(), r.view()));
  Frame<float> b(p.width, p.height);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) b(x, y) = sim.bias()(x, y);
  return b;
}

}  // namespace

TEST(SimulateLowFreq, ShadingHasItsStdAndAboutOneCellOfCorrelation) {
  // A B-spline through white knots has the autocorrelation of a degree-7 B-spline: 0.49 at a
  // lag of one knot spacing, so the half-correlation lag is about one cell. Averaged over
  // seeds to keep the estimate's own spread small.
  for (double cell : {16.0, 64.0}) {
    double lag_sum = 0;
    const int seeds = 6;
    for (int s = 1; s <= seeds; ++s) {
      SimulationParams p = lf_only(640, 480);
      p.shading_sigma = 150;
      p.shading_cell = cell;
      p.seed = static_cast<std::uint64_t>(s);
      const std::vector<double> b = plane(bias_of(p).view());
      EXPECT_NEAR(std_of(b), 150.0, 0.01) << "cell " << cell;
      EXPECT_NEAR(mean_of(b), 0.0, 0.01);
      lag_sum += half_lag(b, 640, 480);
    }
    const double lag = lag_sum / seeds;
    EXPECT_GT(lag, 0.75 * cell) << "cell " << cell;
    EXPECT_LT(lag, 1.15 * cell) << "cell " << cell;
  }
}

TEST(SimulateLowFreq, BandsAreColumnsPlusHalfAsStrongRows) {
  SimulationParams p = lf_only(320, 240);
  p.bands_sigma = 60;
  p.bands_width = 25;
  const Frame<float> b = bias_of(p);
  std::vector<double> col, row;
  for (int x = 0; x < 320; ++x) col.push_back(b(x, 0) - b(0, 0));
  for (int y = 0; y < 240; ++y) row.push_back(b(0, y) - b(0, 0));
  // Exactly separable: b(x, y) = c(x) + r(y).
  for (int y = 0; y < 240; y += 7)
    for (int x = 0; x < 320; x += 5)
      ASSERT_NEAR(b(x, y) - b(0, 0),
                  col[static_cast<std::size_t>(x)] + row[static_cast<std::size_t>(y)], 1e-3);
  EXPECT_NEAR(std_of(col), 60.0, 0.01);
  EXPECT_NEAR(std_of(row), 30.0, 0.01);
  const int lag = half_lag(col, 320, 1);
  EXPECT_GE(lag, 12);
  EXPECT_LE(lag, 35);
}

TEST(SimulateLowFreq, SeedReproducesAndOtherStreamsStay) {
  SimulationParams p = test::sim_shape(96, 64, 4, 14);
  p.seed = 5;
  SimulationParams q = p;
  q.shading_sigma = 100;
  q.bands_sigma = 40;
  Simulator a(p), b(q), c(q);
  SimulationParams q2 = q;
  q2.seed = 6;
  Simulator d(q2);
  Frame<float> ta(96, 64), tb(96, 64), tc(96, 64), td(96, 64);
  Frame<std::uint16_t> ra(96, 64), rb(96, 64), rc(96, 64), rd(96, 64);
  double diff_seed = 0;
  while (a.next(ta.view(), ra.view())) {
    ASSERT_TRUE(b.next(tb.view(), rb.view()));
    ASSERT_TRUE(c.next(tc.view(), rc.view()));
    ASSERT_TRUE(d.next(td.view(), rd.view()));
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 96; ++x) {
        ASSERT_EQ(rb(x, y), rc(x, y));  // same seed, same frames
        ASSERT_EQ(ta(x, y), tb(x, y));  // the scene does not depend on the pattern
        ASSERT_EQ(a.gain()(x, y), b.gain()(x, y));
        diff_seed += std::fabs(b.bias()(x, y) - d.bias()(x, y));
      }
  }
  EXPECT_GT(diff_seed, 0);
  // The low-frequency part is b's bias minus a's (same per-pixel bias): std 100 shading plus
  // 40 and 20 DN bands, independent, so about sqrt(100² + 40² + 20²).
  std::vector<double> lf;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) lf.push_back(b.bias()(x, y) - a.bias()(x, y));
  EXPECT_GT(std_of(lf), 60.0);
  EXPECT_LT(std_of(lf), 160.0);
}

TEST(SimulateLowFreq, NullTestIsTruthPlusNoise) {
  for (Motion mo : {Motion::pan, Motion::jitter, Motion::still}) {
    SimulationParams p = test::sim14(64, 48, 30, 0.08, 250, 0);  // gain/bias: see no_pattern
    p.col_stripe_sigma = 50;
    p.drift_beta = 0.99;
    p.no_pattern = true;
    p.motion = mo;
    Simulator sim(p);
    Frame<float> t(64, 48);
    Frame<std::uint16_t> r(64, 48);
    while (sim.next(t.view(), r.view()))
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
          ASSERT_EQ(sim.gain()(x, y), 1.0f);
          ASSERT_EQ(sim.bias()(x, y), 0.0f);
          ASSERT_EQ(r(x, y), static_cast<std::uint16_t>(std::floor(double(t(x, y)) + 0.5)));
        }
  }
  // With noise: raw − truth has mean 0 and the noise's std.
  SimulationParams p = test::sim_shape(128, 96, 10, 14);
  p.noise_sigma = 8;
  p.no_pattern = true;
  Simulator sim(p);
  Frame<float> t(128, 96);
  Frame<std::uint16_t> r(128, 96);
  std::vector<double> e;
  while (sim.next(t.view(), r.view()))
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) e.push_back(r(x, y) - double(t(x, y)));
  EXPECT_NEAR(mean_of(e), 0.0, 0.1);
  EXPECT_NEAR(std_of(e), std::sqrt(64.0 + 1.0 / 12), 0.15);  // noise + rounding
}

TEST(SimulateLowFreq, ValidationNamesTheParameter) {
  SimulationParams p = lf_only(32, 32);
  p.shading_sigma = 20000;  // above 2^14
  EXPECT_THROW(p.validate(), InvalidArgument);
  ParamMap given{{"no-pattern", 1}, {"shading-sigma", 10}};
  try {
    SimulationParams::table().read("simulate", given);
    FAIL() << "shading-sigma with no-pattern was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("shading-sigma"), std::string::npos) << e.what();
  }
  ParamMap cell_only{{"shading-cell", 10}};
  EXPECT_THROW(SimulationParams::table().read("simulate", cell_only), InvalidArgument);
  SimulationParams n = lf_only(16, 16);
  n.no_pattern = true;
  Frame<float> tmpl(16, 16);
  EXPECT_THROW(Simulator(n, SceneSource::synthetic, {}, tmpl.view()), InvalidArgument);
}
