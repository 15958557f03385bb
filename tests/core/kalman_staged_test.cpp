// SPDX-License-Identifier: Apache-2.0
// The staged Kalman kernel (kalman-dg, kalman-robust): SIMD against the scalar reference on every
// compiled target, odd shapes and borders, every stage on and off; the scalar reference against
// a naive double-precision transcription; the kalman-robust corrector's guarantees.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman_robust.hpp"

using namespace irnuc;

namespace {

// A moving smooth scene with an edge, per-pixel gain and bias, noise, and every few frames a
// still frame (identical to the previous one), in any pixel type.
template <class T>
std::vector<std::vector<T>> make_frames(int w, int h, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(1.0, 0.05), b(0.0, 300.0), noise(0.0, 6.0);
  const double hi = std::is_same_v<T, std::uint8_t> ? 255.0 : 16383.0;
  const double scale = hi / 16383.0;
  std::vector<double> gain(static_cast<std::size_t>(w) * h), bias(gain.size());
  for (auto& v : gain) v = g(rng);
  for (auto& v : bias) v = b(rng) * scale;
  std::vector<std::vector<T>> out;
  for (int k = 0; k < n; ++k) {
    if (k % 5 == 3) {
      out.push_back(out.back());
      continue;
    }
    std::vector<T> f(gain.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double sx = x + 0.7 * k, sy = y + 0.3 * k;
        double t =
            6000 + 2500 * std::sin(0.21 * sx) * std::cos(0.17 * sy) + (sx > 0.5 * w + 3 ? 3000 : 0);
        t *= scale;
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        double v = std::clamp(gain[i] * t + bias[i] + noise(rng) * scale, 0.0, hi);
        if constexpr (!std::is_same_v<T, float>) v = std::round(v);
        f[i] = static_cast<T>(v);
      }
    out.push_back(std::move(f));
  }
  return out;
}

struct StateSet {
  int w, h;
  std::vector<float> a, b, paa, pab, pbb, yref, tref, out;
  StateSet(int w_, int h_)
      : w(w_),
        h(h_),
        a(static_cast<std::size_t>(w_) * h_, 1.0f),
        b(a.size(), 0.0f),
        paa(a.size(), 0.0025f),
        pab(a.size(), 0.0f),
        pbb(a.size(), 90000.0f),
        yref(a.size(), 0.0f),
        tref(a.size(), 0.0f),
        out(a.size(), 0.0f) {}
  detail::StagedPlanes planes(const float* t_ext) {
    return {{a.data(), b.data(), paa.data(), pab.data(), pbb.data(), w, h},
            yref.data(),
            tref.data(),
            t_ext};
  }
};

struct Stages {
  const char* name;
  float gate;
  bool on_mean, predict, revert;
  float edge, gs, clamp, bound;
  bool flat, ext;
};

const Stages kStages[] = {
    {"none", 0, true, false, false, 0, 0, 0, 0, false, false},
    {"gate-T", 12, true, false, true, 0, 0, 0, 0, false, false},
    {"gate-Y-predict", 30, false, true, true, 0, 0, 0, 0, false, false},
    {"edge", 0, true, false, true, 4, 0, 0, 0, false, false},
    {"edge-gate-structure-flat", 12, true, false, true, 16, 0.2f, 0, 0, true, false},
    {"clamp", 0, true, false, false, 0, 0, 150, 0, false, false},
    {"bound", 0, true, false, true, 0, 0, 0, 0.2f, false, false},
    {"external-T", 12, true, false, true, 2, 0, 0, 0, false, true},
    {"all", 12, true, false, true, 16, 0.2f, 400, 0.5f, true, false},
};

detail::StagedConsts consts_for(const Stages& st, const detail::WindowBounds& win, bool first) {
  detail::StagedConsts c;
  c.alpha = 0.9995f;
  c.beta = 0.999f;
  c.r = 250000.0f;
  c.q_a = 2e-6f;
  c.q_b = 90.0f;
  c.revert = st.revert;
  c.gate = first ? 0.0f : st.gate;
  c.gate_on_mean = st.on_mean;
  c.predict = st.predict;
  c.edge = st.edge;
  c.s2 = 200000.0f;
  c.gate_structure = st.gs;
  c.flat_open = st.flat && !first;
  c.flat_r = c.r + st.edge * c.s2 * 0.5f;
  c.clamp = st.clamp;
  if (st.bound > 0) {
    c.out_lo = 4000.0f;
    c.out_hi = 4000.0f + 8000.0f * st.bound;
  }
  c.win = &win;
  return c;
}

// Runs `frames` through the scalar reference (one band) and through the dispatched kernel (split
// into `bands` bands) and returns the largest difference of output and state (0 = bit-identical).
template <class T>
double max_diff(int w, int h, int mask, int keep, const Stages& st, int bands, int frames) {
  const auto seq = make_frames<T>(w, h, frames, static_cast<unsigned>(w * 131 + h));
  const detail::WindowBounds win(w, h, mask / 2, keep);
  detail::KalmanWorkspace ws_ref(w, mask / 2, true), ws(w, mask / 2, true);
  StateSet ref(w, h), simd(w, h);
  std::vector<detail::StagedRowSums> rs_ref(static_cast<std::size_t>(h)), rs(rs_ref.size());
  std::vector<float> t_ext(static_cast<std::size_t>(w) * h);
  double worst = 0;
  for (int k = 0; k < frames; ++k) {
    const auto& f = seq[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < t_ext.size(); ++i)
      t_ext[i] = static_cast<float>(f[i]) * 0.9f + 500.0f;
    const ConstView<T> in(f.data(), w, h);
    const auto c = consts_for(st, win, k == 0);
    detail::staged_band_scalar(in, {}, FrameView<float>(ref.out.data(), w, h),
                               ref.planes(st.ext ? t_ext.data() : nullptr), c, 0, h, ws_ref,
                               rs_ref.data());
    for (int b = 0; b < bands; ++b)
      detail::staged_band(in, {}, FrameView<float>(simd.out.data(), w, h),
                          simd.planes(st.ext ? t_ext.data() : nullptr), c, b * h / bands,
                          (b + 1) * h / bands, ws, rs.data());
    for (std::size_t i = 0; i < ref.out.size(); ++i) {
      for (auto [p, q] :
           {std::pair{&ref.out, &simd.out}, std::pair{&ref.a, &simd.a}, std::pair{&ref.b, &simd.b},
            std::pair{&ref.paa, &simd.paa}, std::pair{&ref.pab, &simd.pab},
            std::pair{&ref.pbb, &simd.pbb}, std::pair{&ref.tref, &simd.tref}}) {
        const float u = (*p)[i], v = (*q)[i];
        if (std::memcmp(&u, &v, sizeof u) != 0)
          worst = std::max(
              worst, std::isnan(u - v) ? 1e30 : std::fabs(static_cast<double>(u) - v) + 1e-30);
      }
    }
    for (int y = 0; y < h; ++y)
      EXPECT_EQ(rs_ref[y].updated, rs[y].updated) << "row " << y << " frame " << k;
  }
  return worst;
}

template <class T>
void all_cases(const char* type) {
  const std::pair<int, int> shapes[] = {{1, 1},  {3, 97},  {97, 3}, {61, 7},
                                        {7, 61}, {97, 61}, {33, 17}};
  const auto targets = detail::kalman_simd_targets();
  for (const auto& target : targets) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    for (auto [w, h] : shapes)
      for (int mask : {1, 3, 21})
        for (int keep : {0, 2, mask / 2})
          for (const auto& st : kStages) {
            const int bands = std::min(h, 3);
            const double d = max_diff<T>(w, h, mask, keep, st, bands, 7);
            EXPECT_EQ(d, 0.0) << type << " " << w << "x" << h << " mask " << mask << " keep "
                              << keep << " stages " << st.name << " target " << target;
            if (d != 0.0) {
              detail::kalman_force_simd_target("");
              return;
            }
          }
  }
  detail::kalman_force_simd_target("");
}

}  // namespace

TEST(StagedKernel, U16SimdMatchesScalarBitForBitEveryShapeStageTarget) {
  all_cases<std::uint16_t>("u16");
}
TEST(StagedKernel, U8SimdMatchesScalarBitForBitEveryShapeStageTarget) {
  all_cases<std::uint8_t>("u8");
}

TEST(StagedKernel, F32SimdMatchesScalarClosely) {
  // f32 window sums are added in a different order (double prefix in vectors): T may differ in
  // the last bit, nothing more.
  for (const auto& target : detail::kalman_simd_targets()) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    for (const auto& st : kStages) {
      const double d = max_diff<float>(61, 37, 21, 2, st, 2, 6);
      EXPECT_LT(d, 0.05) << st.name << " " << target;
    }
  }
  detail::kalman_force_simd_target("");
}

namespace {

// The staged update written plainly in double: window sums by direct summation over the
// border-symmetric window, R_eff from the window variance, the update of eqs 5–7 (gain reverting
// to 1 or 0), the innovation limit, the guard and the bounded output.
struct NaiveStaged {
  int w, h, r, keep;
  double alpha, beta, R, qa, qb, edge, s2, a_off, clamp, lo, hi;
  std::vector<double> A, B, Paa, Pab, Pbb;
  NaiveStaged(int w_, int h_, int mask, int keep_, const detail::StagedConsts& c)
      : w(w_),
        h(h_),
        r(mask / 2),
        keep(keep_),
        alpha(c.alpha),
        beta(c.beta),
        R(c.r),
        qa(c.q_a),
        qb(c.q_b),
        edge(c.edge),
        s2(c.s2),
        a_off(c.revert ? 1.0 - c.alpha : 0.0),
        clamp(c.clamp > 0 ? c.clamp : HUGE_VAL),
        lo(c.out_lo),
        hi(c.out_hi),
        A(static_cast<std::size_t>(w_) * h_, 1.0),
        B(A.size(), 0.0),
        Paa(A.size(), 0.0025),
        Pab(A.size(), 0.0),
        Pbb(A.size(), 90000.0) {}
  static void bounds(int i, int n, int r, int keep, int& lo, int& hi) {
    const int hw = std::min(r, std::max(std::min(i, n - 1 - i), keep));
    lo = std::max(0, i - hw);
    hi = std::min(n - 1, i + hw);
  }
  template <class T>
  std::vector<double> step(const std::vector<T>& y, const float* t_ext) {
    std::vector<double> out(y.size());
    for (int py = 0; py < h; ++py)
      for (int px = 0; px < w; ++px) {
        int xa, xb, ya, yb;
        bounds(px, w, r, keep, xa, xb);
        bounds(py, h, r, keep, ya, yb);
        double s = 0, sq = 0;
        for (int yy = ya; yy <= yb; ++yy)
          for (int xx = xa; xx <= xb; ++xx) {
            const double v = y[static_cast<std::size_t>(yy) * w + xx];
            s += v;
            sq += v * v;
          }
        const double n = static_cast<double>(xb - xa + 1) * (yb - ya + 1);
        const double mean = s / n, excess = std::max(0.0, sq / n - mean * mean - s2);
        const std::size_t i = static_cast<std::size_t>(py) * w + px;
        const double t = t_ext ? t_ext[i] : mean;
        const double Reff = R + edge * excess;
        const double u = Paa[i] * t + Pab[i], v = Pab[i] * t + Pbb[i];
        const double F = t * u + v + Reff;
        const double e = std::clamp(y[i] - (A[i] * t + B[i]), -clamp, clamp);
        const double ka = alpha * u / F, kb = beta * v / F;
        A[i] = std::max(alpha * A[i] + a_off + ka * e, 1e-3);
        B[i] = beta * B[i] + kb * e;
        const double m00 = Paa[i] - u * u / F, m01 = Pab[i] - u * v / F, m11 = Pbb[i] - v * v / F;
        Paa[i] = alpha * alpha * m00 + qa;
        Pab[i] = alpha * beta * m01;
        Pbb[i] = beta * beta * m11 + qb;
        out[i] = std::clamp((y[i] - B[i]) / A[i], lo, hi);
      }
    return out;
  }
};

}  // namespace

TEST(StagedKernel, MatchesNaiveDoubleReferenceOddShapesBordersStagesTargets) {
  // Every stage but the gate (whose decisions at the threshold could flip between float and
  // double; the gate is covered bit for bit against the scalar reference above), on odd shapes,
  // every border window, every SIMD target. 14-bit data, 30 frames, within 0.5 DN.
  const std::pair<int, int> shapes[] = {{1, 1}, {3, 97}, {61, 7}, {53, 41}};
  const Stages stages[] = {
      {"none", 0, true, false, false, 0, 0, 0, 0, false, false},
      {"revert", 0, true, false, true, 0, 0, 0, 0, false, false},
      {"edge", 0, true, false, true, 4, 0, 0, 0, false, false},
      {"clamp", 0, true, false, true, 0, 0, 150, 0, false, false},
      {"bound", 0, true, false, true, 0, 0, 0, 0.2f, false, false},
      {"external-T", 0, true, false, true, 2, 0, 0, 0, false, true},
      {"all", 0, true, false, true, 16, 0, 400, 0.5f, false, false},
  };
  double worst = 0;
  for (const auto& target : detail::kalman_simd_targets()) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    for (auto [w, h] : shapes)
      for (int mask : {3, 15})
        for (int keep : {0, 2, mask / 2})
          for (const auto& st : stages) {
            const auto seq = make_frames<std::uint16_t>(w, h, 30, 7);
            const detail::WindowBounds win(w, h, mask / 2, keep);
            const auto c = consts_for(st, win, false);
            NaiveStaged naive(w, h, mask, keep, c);
            detail::KalmanWorkspace ws(w, mask / 2, true);
            StateSet s(w, h);
            std::vector<detail::StagedRowSums> rs(static_cast<std::size_t>(h));
            std::vector<float> t_ext(static_cast<std::size_t>(w) * h);
            double d = 0;
            for (const auto& f : seq) {
              for (std::size_t i = 0; i < t_ext.size(); ++i)
                t_ext[i] = static_cast<float>(f[i]) * 0.9f + 500.0f;
              const float* te = st.ext ? t_ext.data() : nullptr;
              detail::staged_band(ConstView<std::uint16_t>(f.data(), w, h), {},
                                  FrameView<float>(s.out.data(), w, h), s.planes(te), c, 0, h, ws,
                                  rs.data());
              const auto ref = naive.step(f, te);
              for (std::size_t i = 0; i < ref.size(); ++i)
                d = std::max(d, std::fabs(ref[i] - s.out[i]));
            }
            EXPECT_LT(d, 0.5) << w << "x" << h << " mask " << mask << " keep " << keep << " "
                              << st.name << " " << target;
            worst = std::max(worst, d);
          }
  }
  detail::kalman_force_simd_target("");
  ::testing::Test::RecordProperty("max_abs_diff_dn", std::to_string(worst));
}

TEST(KalmanRobust, StillSceneNeverLearns) {
  // A still structured scene with temporal noise: after the first frame the gate stays shut on
  // (nearly) every pixel and the state does not move.
  const int w = 64, h = 48;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 8.0);
  auto base = make_frames<std::uint16_t>(w, h, 1, 11)[0];
  auto c = make_corrector("kalman-robust", w, h, {{"threads", 2}});
  std::vector<float> out(base.size());
  std::vector<float> b1;
  for (int k = 0; k < 120; ++k) {
    std::vector<std::uint16_t> f(base.size());
    for (std::size_t i = 0; i < f.size(); ++i)
      f[i] = static_cast<std::uint16_t>(std::clamp(std::round(base[i] + noise(rng)), 0.0, 16383.0));
    c->process(ConstView<std::uint16_t>(f.data(), w, h), FrameView<float>(out.data(), w, h));
    const auto st = c->state();
    if (k == 1) b1.assign(st.bias.data, st.bias.data + f.size());
    if (k > 1) {
      ASSERT_TRUE(c->diagnostics().has("updated-fraction"));
      EXPECT_LT(c->diagnostics().get("updated-fraction"), 0.01) << "frame " << k;
    }
  }
  const auto st = c->state();
  double moved = 0;
  for (std::size_t i = 0; i < b1.size(); ++i) moved += std::fabs(st.bias.data[i] - b1[i]);
  EXPECT_LT(moved / static_cast<double>(b1.size()), 0.5) << "mean |ΔB| over 118 still frames (DN)";
}

TEST(KalmanRobust, BoundedAndFiniteOnDeadStuckSaturatedAndNonFinitePixels) {
  const int w = 45, h = 33;
  auto seq = make_frames<float>(w, h, 200, 5);
  auto c = make_corrector("kalman-robust", w, h, {{"threads", 3}});
  std::vector<float> out(static_cast<std::size_t>(w) * h);
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 200; ++k) {
    auto f = seq[static_cast<std::size_t>(k)];
    f[0] = 0;            // dead
    f[5] = 12000;        // stuck
    f[w + 3] = 16383;    // saturated
    f[2 * w + 7] = nan;  // always NaN
    f[3 * w + 9] = (k % 3) ? inf : -inf;
    if (k % 7 == 0)
      for (int x = 0; x < w; ++x) f[static_cast<std::size_t>(10) * w + x] = nan;  // a bad row
    if (k == 50) std::fill(f.begin(), f.begin() + w * 5, nan);
    c->process(ConstView<float>(f.data(), w, h), FrameView<float>(out.data(), w, h));
    float lo = inf, hi = -inf;
    for (float v : f)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    const float range = hi - lo;
    for (std::size_t i = 0; i < out.size(); ++i) {
      ASSERT_TRUE(std::isfinite(out[i])) << "pixel " << i << " frame " << k;
      ASSERT_GE(out[i], lo - range) << "pixel " << i << " frame " << k;
      ASSERT_LE(out[i], hi + range) << "pixel " << i << " frame " << k;
    }
    const auto st = c->state();
    for (std::size_t i = 0; i < out.size(); ++i) {
      ASSERT_TRUE(std::isfinite(st.gain.data[i]) && st.gain.data[i] >= 1e-3f) << i;
      ASSERT_TRUE(std::isfinite(st.bias.data[i])) << i;
    }
  }
}

TEST(KalmanRobust, BoundedOnU16WithDeadStuckAndSaturatedPixelsWithAndWithoutDestriping) {
  // u16 input takes the frame range from the kernel and bounds the output afterwards (in the
  // destriping pass, or in its own pass when the stage is off).
  const int w = 37, h = 29;
  for (double destripe : {0.05, 0.0}) {
    auto seq = make_frames<std::uint16_t>(w, h, 150, 13);
    auto c = make_corrector("kalman-robust", w, h, {{"threads", 2}, {"destripe", destripe}});
    std::vector<float> out(static_cast<std::size_t>(w) * h);
    for (int k = 0; k < 150; ++k) {
      auto f = seq[static_cast<std::size_t>(k)];
      f[0] = 0;
      f[3] = 9000;
      f[w + 1] = 16383;
      if (k % 11 == 0) f[5 * w + 5] = 0;  // flickering dead pixel
      c->process(ConstView<std::uint16_t>(f.data(), w, h), FrameView<float>(out.data(), w, h));
      const auto [mn, mx] = std::minmax_element(f.begin(), f.end());
      const float lo = *mn, hi = *mx, range = hi - lo;
      for (std::size_t i = 0; i < out.size(); ++i) {
        ASSERT_TRUE(std::isfinite(out[i])) << i << " frame " << k;
        ASSERT_GE(out[i], lo - range) << i << " frame " << k << " destripe " << destripe;
        ASSERT_LE(out[i], hi + range) << i << " frame " << k << " destripe " << destripe;
      }
    }
  }
}

TEST(KalmanRobust, ResultDoesNotDependOnThreads) {
  const int w = 97, h = 61;
  const auto seq = make_frames<std::uint16_t>(w, h, 30, 9);
  auto c1 = make_corrector("kalman-robust", w, h, {{"threads", 1}});
  auto c3 = make_corrector("kalman-robust", w, h, {{"threads", 3}});
  std::vector<float> o1(static_cast<std::size_t>(w) * h), o3(o1.size());
  for (const auto& f : seq) {
    c1->process(ConstView<std::uint16_t>(f.data(), w, h), FrameView<float>(o1.data(), w, h));
    c3->process(ConstView<std::uint16_t>(f.data(), w, h), FrameView<float>(o3.data(), w, h));
    ASSERT_EQ(0, std::memcmp(o1.data(), o3.data(), o1.size() * sizeof(float)));
  }
}

TEST(KalmanRobust, IsFirstInTheRegistryAndRoundTripsItsParameters) {
  EXPECT_EQ(methods().front().name, "kalman-robust");
  KalmanRobustParams p;
  p.gate = 12;
  p.edge_weight = 3;
  const auto& t = KalmanRobustParams::table();
  const auto q = t.read("kalman-robust", t.write(p));
  EXPECT_EQ(t.write(q), t.write(p));
  EXPECT_THROW(t.read("kalman-robust", {{"edge-weight", -1}}), InvalidArgument);
  EXPECT_EQ(default_method_name(), "kalman-robust");
  EXPECT_THROW(make_corrector("kalman-robust", 8, 8, {{"no-such", 1}}), InvalidArgument);
}
