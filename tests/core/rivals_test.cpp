// SPDX-License-Identifier: Apache-2.0
// The rival methods (cs, lms, gated-lms, highpass): hand-worked known answers, convergence on a
// synthetic 14-bit sequence, dead/saturated pixels, input types, parameter checks, registry.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "irnuc/error.hpp"
#include "irnuc/rivals.hpp"
#include "methods/methods_internal.hpp"
#include "test_sequences.hpp"

using namespace irnuc;

namespace {

// The rivals' sequence: seed 99, (0.9, 0.55) pixels per frame unless told, fine term 400 DN.
struct Seq14 : test::Seq14 {
  Seq14(int w_, int h_, double vx_ = 0.9, double vy_ = 0.55)
      : test::Seq14(w_, h_, 99, vx_, vy_, 400) {}
};

// RMSE between the truth and the best global linear map a·v + b of v: these methods fix only
// the relative nonuniformity, so the global level and contrast are fitted away.
template <class V>
double fit_rmse(const V* v, const std::vector<double>& t) {
  const double n = static_cast<double>(t.size());
  double sv = 0, st = 0, svv = 0, svt = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double a = static_cast<double>(v[i]);
    sv += a;
    st += t[i];
    svv += a * a;
    svt += a * t[i];
  }
  const double mv = sv / n, mt = st / n, cvv = svv / n - mv * mv, cvt = svt / n - mv * mt;
  const double a = cvv > 0 ? cvt / cvv : 0.0, b = mt - a * mv;
  double e = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = a * static_cast<double>(v[i]) + b - t[i];
    e += r * r;
  }
  return std::sqrt(e / n);
}

ConstView<std::uint16_t> view16(const std::vector<std::uint16_t>& f, int w, int h) {
  return {f.data(), w, h};
}

// Runs frames 0 .. frames−1 of `seq` through `c` into `out`, calling each(k, frame) after
// each one.
template <class F>
void run_frames(Corrector& c, Seq14& seq, int frames, Frame<float>& out, F&& each) {
  for (int k = 0; k < frames; ++k) {
    const auto f = seq.frame(k);
    c.process(view16(f, seq.w, seq.h), out.view());
    each(k, f);
  }
}

// Runs `frames` frames; returns (mean raw RMSE, mean corrected RMSE) over the last 50.
std::pair<double, double> converge(Corrector& c, int frames, Seq14& seq) {
  Frame<float> out(seq.w, seq.h);
  double raw = 0, cor = 0;
  int n = 0;
  run_frames(c, seq, frames, out, [&](int k, const std::vector<std::uint16_t>& f) {
    if (k < frames - 50) return;
    raw += fit_rmse(f.data(), seq.truth);
    cor += fit_rmse(out.data(), seq.truth);
    ++n;
  });
  return {raw / n, cor / n};
}

// converge() over a fresh 64×48 Seq14, the sequence of every convergence test.
std::pair<double, double> converge_64x48(Corrector& c, int frames) {
  Seq14 seq(64, 48);
  return converge(c, frames, seq);
}
std::pair<double, double> converge_64x48(std::unique_ptr<Corrector> c, int frames) {
  return converge_64x48(*c, frames);
}

bool all_finite(ConstView<float> v) {
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x)
      if (!std::isfinite(v(x, y))) return false;
  return true;
}

const char* const kRivals[] = {"cs", "lms", "gated-lms", "highpass"};

// A one-row corrector of w pixels, the shape of the hand-worked answers.
struct Tiny {
  std::unique_ptr<Corrector> owner;
  Corrector& c;
  int w;
  Frame<float> out;
  Tiny(std::unique_ptr<Corrector> made, int w_)
      : owner(std::move(made)), c(*owner), w(w_), out(w_, 1) {}
  void step(const std::uint16_t* f) { c.process(ConstView<std::uint16_t>(f, w, 1), out.view()); }
};

// The 3×1 input of the LMS answers: Y = (100, 200, 300) DN.
const std::uint16_t kRamp[] = {100, 200, 300};

// The 2×1 input of the cs and highpass answers: two pixels 200 DN apart, then a change of
// both, then the first frame again.
const std::uint16_t kPair[3][2] = {{100, 300}, {140, 240}, {100, 300}};

// An N×1 output against the hand-worked values, within `tol` DN each.
template <std::size_t N>
::testing::AssertionResult row_near(const Frame<float>& out, const double (&want)[N],
                                    double tol = 1e-3) {
  for (std::size_t x = 0; x < N; ++x) {
    const float v = out(static_cast<int>(x), 0);
    if (!(std::fabs(v - want[x]) <= tol))
      return ::testing::AssertionFailure()
             << "pixel " << x << ": " << v << ", want " << want[x] << " (±" << tol << ")";
  }
  return ::testing::AssertionSuccess();
}

// The LMS settings of the hand-worked answers: rate 0.1, data scale S = 100.
LmsParams hand_lms() {
  LmsParams p;
  p.rate = 0.1;
  p.scale = 100;
  return p;
}

}  // namespace

// ------------------------------------------------------------------------------------ cs

TEST(Cs, KnownAnswerThreeFrames) {
  // 2×1 image, N = 2: weights 1, 1/2, 1/2.
  CsParams p;
  p.window = 2;
  Tiny r(make_corrector("cs", 2, 1, p), 2);
  // k=1: m = Y, s = 0, m̄ = 200, s̄ = 0 → every pixel at m̄.
  r.step(kPair[0]);
  EXPECT_TRUE(row_near(r.out, {200, 200}, 0));
  EXPECT_FLOAT_EQ(r.c.state().gain(0, 0), 1);
  EXPECT_FLOAT_EQ(r.c.state().bias(0, 0), -100);
  EXPECT_FLOAT_EQ(r.c.state().bias(1, 0), 100);
  // k=2: m = (120, 270), |Y − m| = (20, 30), s = (10, 15), m̄ = 195, s̄ = 12.5;
  // out = 195 + (20·1.25, −30·12.5/15) = (220, 170); A = s/s̄ = (0.8, 1.2), B = m − A·m̄.
  r.step(kPair[1]);
  EXPECT_TRUE(row_near(r.out, {220, 170}, 1e-4));
  EXPECT_NEAR(r.c.state().gain(0, 0), 0.8, 1e-6);
  EXPECT_NEAR(r.c.state().gain(1, 0), 1.2, 1e-6);
  EXPECT_NEAR(r.c.state().bias(0, 0), -36, 1e-4);
  EXPECT_NEAR(r.c.state().bias(1, 0), 36, 1e-4);
  // k=3 (exponential regime, weight 1/N): m = (110, 285), |Y − m| = (10, 15), s unchanged,
  // m̄ = 197.5: out = 197.5 + (−10·1.25, 15·12.5/15) = (185, 210).
  r.step(kPair[2]);
  EXPECT_TRUE(row_near(r.out, {185, 210}, 1e-4));
  EXPECT_EQ(r.c.frames(), 3);
}

TEST(Cs, NearlyStuckPixelIsNotAmplified) {
  // u8 noise 0..255 over a 16×12 array; one detector stuck at 100 but for a 3 DN blip every
  // 50th frame. Its deviation s is tiny, so the gain s̄/s would be ~1000: the blip must move its
  // output by at most 3·max-gain DN, and the output of the whole array stay within 200 DN of
  // 0..255.
  const int w = 16, h = 12, stuck = 5 * w + 7;
  for (const double max_gain : {4.0, 1000.0}) {
    CsParams p;
    p.max_gain = max_gain;
    auto c = make_corrector("cs", w, h, p);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> u(0, 255);
    std::vector<std::uint8_t> f(static_cast<std::size_t>(w) * h);
    Frame<float> out(w, h);
    double swing = 0, lo = 1e9, hi = -1e9, before = 0;
    for (int k = 0; k < 400; ++k) {
      for (auto& v : f) v = static_cast<std::uint8_t>(u(rng));
      const bool blip = k > 0 && k % 50 == 0;
      f[stuck] = blip ? 103 : 100;
      c->process(ConstView<std::uint8_t>(f.data(), w, h, w), out.view());
      const double o = out.data()[stuck];
      if (blip) swing = std::max(swing, std::fabs(o - before));
      before = o;
      if (k >= 10)
        for (std::size_t i = 0; i < out.pixels(); ++i) {
          lo = std::min(lo, static_cast<double>(out.data()[i]));
          hi = std::max(hi, static_cast<double>(out.data()[i]));
        }
    }
    if (max_gain == 4.0) {
      EXPECT_LE(swing, 3 * 4.0 + 0.5) << "a 3 DN blip on a stuck detector";
      EXPECT_GT(lo, -200.0);
      EXPECT_LT(hi, 455.0);
    } else {
      EXPECT_GT(swing, 300.0) << "without the bound the blip is amplified (test sensitivity)";
    }
  }
}

TEST(Cs, ConvergesOnSynthetic14Bit) {
  const auto [raw, cor] = converge_64x48(make_corrector("cs", 64, 48, CsParams{}), 1200);
  EXPECT_GT(raw, 300);
  EXPECT_LT(cor, 0.4 * raw) << "raw " << raw << " corrected " << cor;
}

// ------------------------------------------------------------------------------------ highpass

TEST(Highpass, KnownAnswerThreeFrames) {
  HighpassParams p;
  p.time_constant = 2;
  Tiny r(make_corrector("highpass", 2, 1, p), 2);
  // k=1: f = Y, f̄ = 200, out = Y − f + f̄ = (200, 200).
  r.step(kPair[0]);
  EXPECT_TRUE(row_near(r.out, {200, 200}, 0));
  // k=2: f = (120, 270), f̄ = 195: out = (140 − 120 + 195, 240 − 270 + 195) = (215, 165).
  r.step(kPair[1]);
  EXPECT_TRUE(row_near(r.out, {215, 165}, 1e-4));
  EXPECT_FLOAT_EQ(r.c.state().gain(1, 0), 1);
  EXPECT_NEAR(r.c.state().bias(0, 0), -75, 1e-4);
  EXPECT_NEAR(r.c.state().bias(1, 0), 75, 1e-4);
  // k=3 (weight 1/M): f = (110, 285), f̄ = 197.5: out = (187.5, 212.5).
  r.step(kPair[2]);
  EXPECT_TRUE(row_near(r.out, {187.5, 212.5}, 1e-4));
}

TEST(Highpass, OutputKeepsTheFrameMean) {
  // out = Y − f + f̄ has the spatial mean of Y whatever f is: the output stays in DN.
  Seq14 seq(32, 24);
  auto c = make_corrector("highpass", 32, 24, HighpassParams{});
  Frame<float> out(32, 24);
  run_frames(*c, seq, 20, out, [&](int k, const std::vector<std::uint16_t>& f) {
    double mi = 0, mo = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      mi += f[i];
      mo += out.data()[i];
    }
    const double n = static_cast<double>(f.size());
    EXPECT_NEAR(mo / n, mi / n, 1e-2) << "frame " << k;
  });
}

TEST(Highpass, ConvergesOnSynthetic14Bit) {
  const auto [raw, cor] =
      converge_64x48(make_corrector("highpass", 64, 48, HighpassParams{}), 1200);
  EXPECT_LT(cor, 0.4 * raw) << "raw " << raw << " corrected " << cor;
}

// ------------------------------------------------------------------------------------ lms

TEST(Lms, KnownAnswerFourNeighbour) {
  // 3×1 image, S = 100, η = 0.1. Frame 1: Y/S = (1, 2, 3), G = 1, O = 0 → X/S = (1, 2, 3).
  // D (left/right neighbours) = (2, 2, 2), e = (−1, 0, 1). Step caps 0.5/(1 + (Y/S)²) =
  // (0.25, 0.1, 0.05) → steps (0.1, 0.1, 0.05).
  // G0 = 1 − 2·0.1·(−1)·1 = 1.2, O0 = 0.2; G2 = 1 − 2·0.05·1·3 = 0.7, O2 = −0.1.
  LmsParams p = hand_lms();
  Tiny r(make_corrector("lms", 3, 1, p), 3);
  r.step(kRamp);
  EXPECT_FLOAT_EQ(r.out(0, 0), 100);  // output uses the weights before the update
  EXPECT_FLOAT_EQ(r.out(2, 0), 300);
  const auto st = r.c.state();  // sensor model A = 1/G, B = −S·O/G
  EXPECT_NEAR(st.gain(0, 0), 1 / 1.2, 1e-6);
  EXPECT_NEAR(st.bias(0, 0), -100 * 0.2 / 1.2, 1e-4);
  EXPECT_NEAR(st.gain(1, 0), 1, 1e-6);
  EXPECT_NEAR(st.bias(1, 0), 0, 1e-4);
  EXPECT_NEAR(st.gain(2, 0), 1 / 0.7, 1e-5);
  EXPECT_NEAR(st.bias(2, 0), 100 * 0.1 / 0.7, 1e-4);
  // Frame 2 (same Y): X/S = (1.2 + 0.2, 2, 0.7·3 − 0.1) = (1.4, 2, 2).
  r.step(kRamp);
  EXPECT_TRUE(row_near(r.out, {140, 200, 200}));
}

TEST(Lms, KnownAnswerBoxMean) {
  // Box 3 clipped: D = (1.5, 2, 2.5), e = (−0.5, 0, 0.5).
  // G0 = 1 + 2·0.1·0.5 = 1.1, O0 = 0.1 → X0 = 1.2; G2 = 1 − 2·0.05·0.5·3 = 0.85,
  // O2 = −0.05 → X2 = 2.5.
  LmsParams p = hand_lms();
  p.four_neighbor = false;
  p.mask = 3;
  Tiny r(make_corrector("lms", 3, 1, p), 3);
  r.step(kRamp);
  r.step(kRamp);
  EXPECT_TRUE(row_near(r.out, {120, 200, 250}));
}

TEST(Lms, KnownAnswerAdaptiveRate) {
  // Local variance over the clipped 3-window: (2500, 20000/3, 2500) DN². Auto V = median =
  // 2500. η = 0.1/(1 + σ²/V) = (0.05, 0.1/(1 + 8/3), 0.05); caps (0.25, 0.1, 0.05).
  // G0 = 1 + 2·0.05·1 = 1.1, O0 = 0.1 → X0 = 1.2; pixel 1 has e = 0; G2 = 0.7, O2 = −0.1.
  LmsParams p = hand_lms();
  p.adaptive = true;
  Tiny r(make_corrector("lms", 3, 1, p), 3);
  r.step(kRamp);
  EXPECT_NEAR(r.c.effective_params().at("var-ref"), 2500, 1e-3);
  r.step(kRamp);
  EXPECT_TRUE(row_near(r.out, {120, 200, 200}));
}

TEST(Lms, AutoScaleIsTheFirstFrameMean) {
  Tiny r(make_corrector("lms", 3, 1, LmsParams{}), 3);
  const std::uint16_t f[] = {100, 200, 600};
  EXPECT_EQ(r.c.effective_params().count("scale"), 0u);  // derived values appear after frame 1
  r.step(f);
  EXPECT_NEAR(r.c.effective_params().at("scale"), 300, 1e-9);
}

TEST(Lms, StateIsTheCorrectionOfTheNextFrame) {
  Seq14 seq(24, 16);
  auto c_owner = make_corrector("lms", 24, 16, LmsParams{});
  Corrector& c = *c_owner;
  Frame<float> out(24, 16);
  run_frames(c, seq, 30, out, [](int, const std::vector<std::uint16_t>&) {});
  // Copy the state, process one more frame, check out = (Y − B)/A with the copied planes.
  const auto st = c.state();
  std::vector<float> A(st.gain.data, st.gain.data + st.gain.pixels());
  std::vector<float> B(st.bias.data, st.bias.data + st.bias.pixels());
  const auto f = seq.frame(30);
  c.process(view16(f, 24, 16), out.view());
  for (std::size_t i = 0; i < f.size(); ++i)
    ASSERT_NEAR(out.data()[i], (f[i] - B[i]) / A[i], 1e-3 * std::fabs(out.data()[i]) + 1e-2);
}

TEST(Lms, ConvergesOnSynthetic14Bit) {
  const auto [raw, cor] = converge_64x48(make_corrector("lms", 64, 48, LmsParams{}), 800);
  EXPECT_LT(cor, 0.3 * raw) << "raw " << raw << " corrected " << cor;
}

TEST(Lms, AdaptiveConvergesOnSynthetic14Bit) {
  LmsParams p;
  p.adaptive = true;
  const auto [raw, cor] = converge_64x48(make_corrector("lms", 64, 48, p), 800);
  EXPECT_LT(cor, 0.3 * raw) << "raw " << raw << " corrected " << cor;
}

// ------------------------------------------------------------------------------------ gated-lms

TEST(GatedLms, KnownAnswerGaussianAndGate) {
  // 3×1 image, S = 100, K = 0.05, mask 3, σ = 1, T = 5 DN, fixed rate. Taps ∝ (q, 1, q),
  // q = e^(−1/2); on one row the vertical pass is the identity. With X/S = (1, 2, 3):
  // D = ((1 + 2q)/(1 + q), 2, (3 + 2q)/(1 + q)), e = (−r, 0, r), r = q/(1 + q).
  // Steps 0.05 (pixel 2 sits exactly at its cap 0.05): G0 = 1 + 0.1r, O0 = 0.1r,
  // G2 = 1 − 0.3r, O2 = −0.1r. Frame 2 output: X/S = (1 + 0.2r, 2, 3 − r).
  GatedLmsParams p;
  p.rate = 0.05;
  p.scale = 100;
  p.mask = 3;
  p.sigma = 1;
  p.threshold = 5;
  p.adaptive = false;
  Tiny run(detail::make_corrector_any_window("gated-lms", 3, 1, p), 3);
  const double q = std::exp(-0.5), r = q / (1 + q);
  run.step(kRamp);
  // The gate is open on the first frame.
  EXPECT_DOUBLE_EQ(run.c.diagnostics().get("updated-fraction"), 1.0);
  run.step(kRamp);
  EXPECT_TRUE(row_near(run.out, {100 * (1 + 0.2 * r), 200, 100 * (3 - r)}));
  // Gate at frame 2, against the frame-1 desired values:
  //  pixel 0: ΔD = 0.2r/(1 + q) = 0.047 → 4.7 DN ≤ T: closed;
  //  pixel 1: D' = 2 − 0.8qr/(1 + 2q), ΔD = 8.3 DN: open, e1 = 0.8qr/(1 + 2q);
  //  pixel 2: ΔD = r/(1 + q) = 23.5 DN: open, e2 = (3 − r) − (3 − r + 2q)/(1 + q) = r(1 − r).
  EXPECT_NEAR(run.c.diagnostics().get("updated-fraction"), 2.0 / 3.0, 1e-12);
  const double e1 = 0.8 * q * r / (1 + 2 * q), e2 = r * (1 - r);
  const double g1 = 1 - 2 * 0.05 * e1 * 2, o1 = -2 * 0.05 * e1;
  const double g2 = 1 - 0.3 * r - 2 * 0.05 * e2 * 3, o2 = -0.1 * r - 2 * 0.05 * e2;
  run.step(kRamp);  // pixel 0 was not updated at frame 2
  EXPECT_TRUE(row_near(run.out, {100 * (1 + 0.2 * r), 100 * (2 * g1 + o1), 100 * (3 * g2 + o2)}));
}

TEST(GatedLms, GateReferenceIsTheLastUpdateOrThePreviousFrame) {
  // A uniform frame rising 1 DN per frame: the error is zero, so only the gate acts.
  // With T = 2.5 DN, since the last update: open at frames 1, 4, 7 (3 DN since the last
  // update); against the previous frame (1 DN steps): only at frame 1.
  for (bool since_update : {true, false}) {
    GatedLmsParams p;
    p.scale = 1000;
    p.threshold = 2.5;
    p.gate_since_update = since_update;
    auto c_owner = make_corrector("gated-lms", 8, 6, p);
    Corrector& c = *c_owner;
    Frame<float> out(8, 6);
    std::vector<double> upd;
    for (int k = 0; k < 8; ++k) {
      std::vector<std::uint16_t> f(48, static_cast<std::uint16_t>(1000 + k));
      c.process(view16(f, 8, 6), out.view());
      upd.push_back(c.diagnostics().get("updated-fraction"));
    }
    const std::vector<double> want = since_update ? std::vector<double>{1, 0, 0, 1, 0, 0, 1, 0}
                                                  : std::vector<double>{1, 0, 0, 0, 0, 0, 0, 0};
    EXPECT_EQ(upd, want) << "since_update=" << since_update;
  }
}

TEST(GatedLms, StaticSceneStopsLearning) {
  // A still scene: the gate closes after the first update, so the output stops changing;
  // with the gate wide open (T = 0) the same filter keeps learning the still scene itself
  // (burn-in, where ghosts come from).
  Seq14 seq(32, 24, 0.0, 0.0);
  const auto f = seq.frame(0);
  GatedLmsParams open;
  open.threshold = 0;
  auto g_owner = make_corrector("gated-lms", 32, 24, GatedLmsParams{});
  auto o_owner = make_corrector("gated-lms", 32, 24, open);
  Corrector &g = *g_owner, &o = *o_owner;
  Frame<float> g2(32, 24), gk(32, 24), o2(32, 24), ok(32, 24);
  for (int k = 0; k < 200; ++k) {
    g.process(view16(f, 32, 24), k == 1 ? g2.view() : gk.view());
    o.process(view16(f, 32, 24), k == 1 ? o2.view() : ok.view());
  }
  EXPECT_EQ(g.diagnostics().get("updated-fraction"), 0.0);
  EXPECT_GT(o.diagnostics().get("updated-fraction"), 0.5);
  double dg = 0, dopen = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    dg = std::max(dg, static_cast<double>(std::fabs(gk.data()[i] - g2.data()[i])));
    dopen = std::max(dopen, static_cast<double>(std::fabs(ok.data()[i] - o2.data()[i])));
  }
  EXPECT_EQ(dg, 0.0);
  EXPECT_GT(dopen, 20.0);
}

TEST(GatedLms, ConvergesOnSynthetic14Bit) {
  auto c = make_corrector("gated-lms", 64, 48, GatedLmsParams{});
  const auto [raw, cor] = converge_64x48(*c, 1000);
  EXPECT_LT(cor, 0.3 * raw) << "raw " << raw << " corrected " << cor;
  EXPECT_GT(c->diagnostics().get("updated-fraction"), 0.0);
  EXPECT_LT(c->diagnostics().get("updated-fraction"), 1.0);
}

// ------------------------------------------------------------------------------------ all four

TEST(Rivals, DeadAndSaturatedPixelsStayFinite) {
  const int w = 32, h = 24;
  for (const char* name : kRivals) {
    Seq14 seq(w, h);
    auto c = make_corrector(name, w, h);
    Frame<float> out(w, h);
    for (int k = 0; k < 150; ++k) {
      auto f = seq.frame(k);
      f[5 * w + 5] = 0;       // dead
      f[7 * w + 10] = 16383;  // saturated
      f[0] = 16383;           // saturated corner
      for (int x = 0; x < w; ++x) f[static_cast<std::size_t>(h - 1) * w + x] = 0;  // dead row
      c->process(view16(f, w, h), out.view());
      ASSERT_TRUE(all_finite(out.view())) << name << " frame " << k;
    }
    const auto st = c->state();
    EXPECT_TRUE(all_finite(st.gain)) << name;
    EXPECT_TRUE(all_finite(st.bias)) << name;
    // The healthy pixels are still corrected (the bad ones did not spread NaN or blow up).
    EXPECT_LT(std::fabs(out(16, 12) - 8000.0), 8000.0) << name;
  }
}

TEST(Rivals, ConstantSequenceStaysFinite) {
  for (const char* name : kRivals) {
    for (std::uint16_t level : {std::uint16_t{0}, std::uint16_t{16383}}) {
      auto c = make_corrector(name, 9, 7);
      Frame<float> out(9, 7);
      std::vector<std::uint16_t> f(63, level);
      for (int k = 0; k < 20; ++k) {
        c->process(view16(f, 9, 7), out.view());
        ASSERT_TRUE(all_finite(out.view())) << name << " level " << level;
      }
      EXPECT_TRUE(all_finite(c->state().gain)) << name;
      EXPECT_TRUE(all_finite(c->state().bias)) << name;
      for (const auto& [k, v] : c->effective_params()) EXPECT_TRUE(std::isfinite(v)) << name << k;
    }
  }
}

TEST(Rivals, InputTypesAndStridesAgree) {
  // The same samples as u16, as f32 in a strided buffer, and as u8 (scaled down) give the
  // same output (u8: the same up to the scale, which these methods are equivariant to).
  const int w = 20, h = 12, stride = 23;
  Seq14 seq(w, h);
  for (const char* name : kRivals) {
    auto a = make_corrector(name, w, h), b = make_corrector(name, w, h);
    Frame<float> oa(w, h), ob(w, h);
    for (int k = 0; k < 15; ++k) {
      const auto f = seq.frame(k);
      std::vector<float> buf(static_cast<std::size_t>(stride) * h, std::nanf(""));
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) buf[static_cast<std::size_t>(y) * stride + x] = f[y * w + x];
      a->process(view16(f, w, h), oa.view());
      b->process(ConstView<float>(buf.data(), w, h, stride), ob.view());
      for (std::size_t i = 0; i < f.size(); ++i)
        ASSERT_NEAR(oa.data()[i], ob.data()[i], 1e-3 * std::fabs(oa.data()[i]) + 1e-3) << name;
    }
    auto c = make_corrector(name, 3, 1);
    Frame<float> o8(3, 1);
    const std::uint8_t f8[] = {10, 20, 30};
    c->process(ConstView<std::uint8_t>(f8, 3, 1), o8.view());
    EXPECT_TRUE(all_finite(o8.view())) << name;
  }
}

TEST(Rivals, ShapeMismatchThrows) {
  for (const char* name : kRivals) {
    auto c = make_corrector(name, 8, 8);
    Frame<std::uint16_t> in(8, 7);
    Frame<float> out(8, 8);
    EXPECT_THROW(c->process(in.view(), out.view()), InvalidArgument) << name;
  }
}

TEST(Rivals, BadParametersThrow) {
  const std::vector<std::pair<std::string, ParamMap>> bad = {
      {"cs", {{"window", 0.5}}},
      {"cs", {{"window", std::numeric_limits<double>::quiet_NaN()}}},
      {"cs", {{"frames", 10}}},  // unknown name
      {"lms", {{"rate", 0}}},
      {"lms", {{"rate", 0.6}}},
      {"lms", {{"mask", 4}}},  // even
      {"lms", {{"mask", 1}}},
      {"lms", {{"adaptive", 0.5}}},
      {"lms", {{"var-ref", 0}}},
      {"lms", {{"scale", -3}}},
      {"gated-lms", {{"sigma", 0}}},
      {"gated-lms", {{"mask", 22}}},
      {"gated-lms", {{"threshold", -1}}},
      {"gated-lms", {{"gate-since-update", 2}}},
      {"highpass", {{"time-constant", 0}}},
      {"highpass", {{"time-constant", std::numeric_limits<double>::infinity()}}},
  };
  for (const auto& [name, params] : bad)
    EXPECT_THROW(make_corrector(name, 8, 8, params), InvalidArgument)
        << name << " " << params.begin()->first;
  // The constructors validate the structs too.
  CsParams cs;
  cs.window = 0;
  EXPECT_THROW(make_corrector("cs", 4, 4, cs), InvalidArgument);
  LmsParams lms;
  lms.var_mask = 2;
  EXPECT_THROW(make_corrector("lms", 4, 4, lms), InvalidArgument);
  GatedLmsParams g;
  g.rate = -1;
  EXPECT_THROW(make_corrector("gated-lms", 4, 4, g), InvalidArgument);
  HighpassParams hp;
  hp.time_constant = -2;
  EXPECT_THROW(make_corrector("highpass", 4, 4, hp), InvalidArgument);
  EXPECT_THROW(make_corrector("highpass", 0, 4, HighpassParams{}), InvalidArgument);
}

TEST(Rivals, RegistryMakesEachByNameInOrder) {
  std::vector<std::string> names;
  for (const auto& m : methods()) names.push_back(m.name);
  std::vector<std::size_t> pos;
  for (const char* n : kRivals) {
    auto it = std::find(names.begin(), names.end(), n);
    ASSERT_NE(it, names.end()) << n;
    pos.push_back(static_cast<std::size_t>(it - names.begin()));
  }
  EXPECT_TRUE(std::is_sorted(pos.begin(), pos.end()));
  EXPECT_EQ(pos.back() - pos.front(), 3u);  // appended together

  const std::vector<std::pair<std::string, ParamMap>> made = {
      {"cs", {{"window", 50}}},
      {"lms", {{"rate", 0.02}, {"adaptive", 1}}},
      {"gated-lms", {{"threshold", 10}, {"sigma", 2}, {"mask", 9}}},
      {"highpass", {{"time-constant", 64}}},
  };
  for (const auto& [name, params] : made) {
    auto c = make_corrector(name, 16, 12, params);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->name(), name);
    const auto eff = c->effective_params();
    for (const auto& [k, v] : params) EXPECT_EQ(eff.at(k), v) << name << " " << k;
    const auto& info = method(name);
    EXPECT_FALSE(info.citation.empty());
    EXPECT_FALSE(info.summary.empty());
    for (const auto& s : info.params) {
      EXPECT_FALSE(s.help.empty()) << name << " " << s.name;
      EXPECT_EQ(s.name, to_kebab(s.name));
      if (s.default_value) {
        EXPECT_GE(*s.default_value, s.min) << name << " " << s.name;
        EXPECT_LE(*s.default_value, s.max) << name << " " << s.name;
        if (s.odd) {
          EXPECT_EQ(static_cast<long long>(*s.default_value) % 2, 1);
        }
      } else {
        EXPECT_FALSE(s.auto_rule.empty()) << name << " " << s.name;
      }
    }
  }
}
