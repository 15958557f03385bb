// SPDX-License-Identifier: Apache-2.0
// The `kalman` corrector against the naive double-precision equations, plus robustness cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/kalman_rules.hpp"
#include "irnuc/boxmean.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "naive_reference.hpp"
#include "test_sequences.hpp"

using namespace irnuc;

namespace {

// A 14-bit sequence: a smooth scene moving one pixel every few frames (seed 1234, no fine term).
struct Seq14 : test::Seq14 {
  Seq14(int w_, int h_) : test::Seq14(w_, h_, 1234, 0.37, 0.21, 0) {}
};

using test::kalman_model;

}  // namespace

TEST(BoxMean, MatchesNaiveOnOddShapesAndBorders) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> d(0, 65535);
  for (auto [w, h] : {std::pair{1, 1}, {1, 7}, {7, 1}, {5, 3}, {17, 13}, {64, 3}, {33, 40}}) {
    std::vector<std::uint16_t> f(static_cast<std::size_t>(w) * h);
    for (auto& v : f) v = static_cast<std::uint16_t>(d(rng));
    for (int r : {0, 1, 2, 3, 7, 15, 40}) {
      Frame<float> out(w, h);
      box_mean(ConstView<std::uint16_t>(f.data(), w, h), out.view(), r);
      const auto ref = test::naive_box_mean(f, w, h, r);
      for (std::size_t i = 0; i < f.size(); ++i)
        ASSERT_NEAR(out.data()[i], ref[i], 1e-3 + 1e-6 * ref[i]) << w << "x" << h << " r=" << r;
    }
  }
}

TEST(BoxMean, FloatInputAndStride) {
  const int w = 9, h = 6, stride = 13;
  std::vector<float> buf(static_cast<std::size_t>(stride) * h, -1e9f);
  std::vector<float> dense(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      buf[y * stride + x] = dense[y * w + x] =
          0.5f * static_cast<float>(x) - 1.25f * static_cast<float>(y * y);
  Frame<float> out(w, h);
  box_mean(ConstView<float>(buf.data(), w, h, stride), out.view(), 2);
  const auto ref = test::naive_box_mean(dense, w, h, 2);
  for (std::size_t i = 0; i < dense.size(); ++i) EXPECT_NEAR(out.data()[i], ref[i], 1e-4);
}

TEST(Kalman, MatchesNaiveDoubleReferenceOver1500Frames) {
  const int w = 41, h = 23;
  Seq14 seq(w, h);
  KalmanParams p = kalman_model(7, 0.9995, 0.999, 0.05, 300, 2.5e5);
  const double qa = (1 - p.alpha * p.alpha) * 0.05 * 0.05, qb = (1 - p.beta * p.beta) * 300 * 300;
  p.threads = 1;
  auto k_owner = make_corrector("kalman", w, h, p);
  Corrector& k = *k_owner;
  test::NaiveKalman ref(w, h, p.mask, p.alpha, p.beta, 0.05, 300, 2.5e5, qa, qb);
  Frame<float> out(w, h);
  double worst = 0;
  for (int f = 0; f < 1500; ++f) {
    const auto y = seq.frame(f);
    k.process(ConstView<std::uint16_t>(y.data(), w, h), out.view());
    const auto r = ref.step(y);
    for (std::size_t i = 0; i < y.size(); ++i)
      worst = std::max(worst, std::fabs(out.data()[i] - r[i]));
    ASSERT_LT(worst, 0.5) << "frame " << f;
  }
  // The state is the reference's too.
  const auto st = k.state();
  for (int i = 0; i < w * h; i += 37) {
    EXPECT_NEAR(st.gain.data[i], ref.A[i], 1e-4);
    EXPECT_NEAR(st.bias.data[i], ref.B[i], 0.5);
  }
  RecordProperty("max_abs_diff_dn", std::to_string(worst));
}

TEST(Kalman, FirstStepKnownAnswer) {
  // One pixel, mask 1: T = Y. Worked by hand from eqs 5–7 with P0 = diag(1, 4), R = 1, α = β = 1:
  // H = [Y, 1]; for Y = 2: PHᵀ = [2, 4], F = 2·2 + 4 + 1 = 9, K = [2/9, 4/9];
  // innovation = 2 − (1·2 + 0) = 0, so x stays [1, 0] and the output is (2 − 0)/1 = 2;
  // P ← P − PHᵀHP/F = [[1 − 4/9, −8/9], [−8/9, 4 − 16/9]] = [[5/9, −8/9], [−8/9, 20/9]].
  const KalmanParams p = kalman_model(1, 1, 1, 1, 2, 1);
  auto k_owner = make_corrector("kalman", 1, 1, p);
  Corrector& k = *k_owner;
  float y = 2, out = 0;
  k.process(ConstView<float>(&y, 1, 1), FrameView<float>(&out, 1, 1));
  EXPECT_FLOAT_EQ(out, 2.0f);
  const auto s = k.state();
  EXPECT_NEAR(s.p_gain.data[0], 5.0 / 9, 1e-6);
  EXPECT_NEAR(s.p_cross.data[0], -8.0 / 9, 1e-6);
  EXPECT_NEAR(s.p_bias.data[0], 20.0 / 9, 1e-6);
  EXPECT_NEAR(k.diagnostics().get("mean-k-gain"), 2.0 / 9, 1e-6);
  EXPECT_NEAR(k.diagnostics().get("mean-k-bias"), 4.0 / 9, 1e-6);
}

// A constant scene: every method but the paper's filter returns it unchanged on every frame;
// kalman's zero-mean Gauss–Markov model shifts the level by up to (1 − α)/K_A (docs/methods.md,
// "A constant input drifts"), 1234 → 1237.4 DN, the same at every pixel.
TEST(Kalman, ConstantInputKeepsItsLevel) {
  const int w = 20, h = 16;
  std::vector<std::uint16_t> f(static_cast<std::size_t>(w) * h, 1234);
  const ConstView<std::uint16_t> in(f.data(), w, h, w);
  Frame<float> out(w, h);
  for (const auto& m : methods()) {
    if (m.needs_calibration) continue;
    auto c = make_corrector(m.name, w, h);
    float lo = 1e30f, hi = -1e30f;
    for (int k = 0; k < 300; ++k) {
      c->process(in, out.view());
      for (std::size_t i = 0; i < out.pixels(); ++i) {
        lo = std::min(lo, out.data()[i]);
        hi = std::max(hi, out.data()[i]);
      }
      if (m.name == "kalman") {
        EXPECT_FLOAT_EQ(out.data()[0], out.data()[out.pixels() - 1]);
      }
    }
    if (m.name == "kalman") {
      EXPECT_GE(lo, 1234.0f);
      EXPECT_LT(hi, 1234.0f * 1.003f);
    } else {
      EXPECT_EQ(lo, 1234.0f) << m.name;
      EXPECT_EQ(hi, 1234.0f) << m.name;
    }
  }
}

TEST(Kalman, RejectsBadParameters) {
  KalmanParams p;
  p.mask = 4;
  EXPECT_THROW(make_corrector("kalman", 8, 8, p), InvalidArgument);
  p.mask = 3;
  p.alpha = 1.5;
  EXPECT_THROW(make_corrector("kalman", 8, 8, p), InvalidArgument);
  p.alpha = 0.999;
  p.noise_var = -1;
  EXPECT_THROW(make_corrector("kalman", 8, 8, p), InvalidArgument);
  p.noise_var.reset();
  auto k_owner = make_corrector("kalman", 8, 8, p);
  Corrector& k = *k_owner;
  Frame<float> in(9, 8), out(9, 8);
  EXPECT_THROW(k.process(in.view(), out.view()), InvalidArgument);
}

TEST(KalmanRules, ProbeGainGuardsAnIndefiniteCovariance) {
  // A covariance that rounding made indefinite (P = [[1, −10], [−10, 1]]) gives f = H P Hᵀ + R
  // below R: the probe's gain, shared by every Kalman method, divides by max(f, R). T = 2,
  // R = 1, α = β = 1: u = 2·1 − 10 = −8, v = 2·(−10) + 1 = −19, f = 2u + v + 1 = −34 < R, so
  // K = [−8, −19] / 1. (Saved states holding such a P are refused on load, StateLoad tests.)
  const detail::ProbeGain k = detail::probe_gain(1, -10, 1, 2, 1, 1, 1);
  EXPECT_DOUBLE_EQ(k.k_a, -8.0);
  EXPECT_DOUBLE_EQ(k.k_b, -19.0);
  // A definite P is the plain eq. 6: P = I, T = 2, R = 1: u = 2, v = 1, f = 6.
  const detail::ProbeGain g = detail::probe_gain(1, 0, 1, 2, 1, 0.5, 1);
  EXPECT_DOUBLE_EQ(g.k_a, 0.5 * 2 / 6);
  EXPECT_DOUBLE_EQ(g.k_b, 1.0 / 6);
}
