// SPDX-License-Identifier: Apache-2.0
// The SIMD, multi-threaded `kalman` kernel against the scalar reference, on every compiled SIMD
// target; the local mean; the worker pool; long-run stability with dead and saturated pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "engine/kalman_driver.hpp"
#include "engine/kalman_kernel.hpp"
#include "engine/kalman_state.hpp"
#include "framework/thread_pool.hpp"
#include "irnuc/boxmean.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/kalman.hpp"
#include "irnuc/two_point.hpp"
#include "methods/methods_internal.hpp"
#include "naive_reference.hpp"
#include "test_sequences.hpp"

// Counts plain operator new calls while armed: process() must not allocate. The replacement
// pair is malloc/free (also what sanitizers expect); aligned new/delete keep their defaults.
namespace {
std::atomic<bool> g_count_allocs{false};
std::atomic<long> g_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_count_allocs.load(std::memory_order_relaxed))
    g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC cannot see that the matching operator new above is malloc-based.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

using namespace irnuc;

namespace {

// A moving smooth scene with per-pixel gain and bias, rendered in any pixel type; frames differ
// so the filter state keeps changing.
template <class T>
struct Scene {
  int w, h;
  double lo, hi;  // clamp range of the samples
  std::vector<double> gain, bias;
  std::mt19937 rng;
  Scene(int w_, int h_, double lo_, double hi_, unsigned seed)
      : w(w_),
        h(h_),
        lo(lo_),
        hi(hi_),
        gain(static_cast<std::size_t>(w_) * h_),
        bias(gain.size()),
        rng(seed) {
    std::normal_distribution<double> g(1.0, 0.08), b(0.0, 0.03 * (hi - lo));
    for (auto& v : gain) v = g(rng);
    for (auto& v : bias) v = b(rng);
  }
  std::vector<T> frame(int k) {
    std::normal_distribution<double> noise(0.0, 0.002 * (hi - lo));
    std::vector<T> f(gain.size());
    const double mid = 0.5 * (lo + hi), amp = 0.35 * (hi - lo);
    std::vector<double> sx(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) sx[x] = amp * std::sin(0.23 * x + 0.05 * k);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double t = mid + sx[x] * std::cos(0.17 * y - 0.03 * k);
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        double v = std::clamp(gain[i] * t + bias[i] + noise(rng), lo, hi);
        if constexpr (!std::is_same_v<T, float>) v = std::round(v);
        f[i] = static_cast<T>(v);
      }
    return f;
  }
};

struct FilterSetup {
  double sa, sb, r, alpha = 0.9995, beta = 0.999;
  double qa() const { return (1 - alpha * alpha) * sa * sa; }
  double qb() const { return (1 - beta * beta) * sb * sb; }
};

template <class T>
FilterSetup setup_for() {
  if constexpr (std::is_same_v<T, std::uint8_t>)
    return {0.05, 8.0, 4.0};
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return {0.05, 900.0, 100.0};
  else
    return {0.05, 30.0, 2.0};
}

// The scalar reference kernel driving its own state, initialised as the `kalman` method does.
struct ScalarRef : detail::KalmanDriver {
  detail::KalmanConsts c;
  ScalarRef(int w_, int h_, int mask, const FilterSetup& s)
      : KalmanDriver(w_, h_, mask / 2, s.sa, s.sb) {
    c = {static_cast<float>(s.alpha), static_cast<float>(s.beta), static_cast<float>(s.r),
         static_cast<float>(s.qa()),  static_cast<float>(s.qb()), mask / 2};
  }
  double abs_k_a = 0, abs_k_b = 0;  // mean |K| of the last step: the scale of its sums' rounding
  // The corrector's input level (signed f32 scenes run shifted): the same on both sides.
  detail::InputLevel level;
  bool first = true;
  void step(AnyConstView in_raw, FrameView<float> out) {
    if (first) level.choose(in_raw);
    first = false;
    const AnyConstView in = level.apply(in_raw);
    Frame<float> t(w, h);
    box_mean(in, t.view(), c.radius);
    abs_k_a = abs_k_b = 0;
    for (std::size_t i = 0; i < t.pixels(); ++i) {
      const double ti = t.data()[i], u = paa.data()[i] * ti + pab.data()[i];
      const double v = pab.data()[i] * ti + pbb.data()[i], f = ti * u + v + c.r;
      abs_k_a += std::fabs(c.alpha * u / f) / static_cast<double>(t.pixels());
      abs_k_b += std::fabs(c.beta * v / f) / static_cast<double>(t.pixels());
    }
    detail::kalman_band_scalar(in, out, planes(), c, 0, h, ws, rows.data());
    level.restore(out);
  }
  double mean(double detail::KalmanRowSums::*m) const {
    double s = 0;
    for (const auto& r : rows) s += r.*m;
    return s / (static_cast<double>(w) * h);
  }
};

KalmanParams params_for(int mask, int threads, const FilterSetup& s) {
  KalmanParams p = test::kalman_model(mask, s.alpha, s.beta, s.sa, s.sb, s.r);
  p.q_gain = s.qa();
  p.q_bias = s.qb();
  p.threads = threads;
  return p;
}

// Tolerances: integer input must match bit for bit; f32 input may differ by the rounding order
// of the window sums (ulps of T), far below the 0.5 DN requirement.
template <class T>
constexpr bool kExact = !std::is_same_v<T, float>;

// The scalar reference's outputs, diagnostics and final state for one sequence: computed once,
// then compared against every target and thread count.
template <class T>
struct RefRun {
  int w, h, mask;
  FilterSetup s;
  std::vector<std::vector<T>> frames;
  std::vector<Frame<float>> outs;
  std::vector<std::array<double, 4>> diag, diag_scale;  // means of P_AA, P_BB, K_A, K_B; |.| scale
  std::unique_ptr<ScalarRef> ref;

  RefRun(int w_, int h_, int mask_, int nframes) : w(w_), h(h_), mask(mask_), s(setup_for<T>()) {
    const double hi = std::is_same_v<T, std::uint8_t>    ? 255
                      : std::is_same_v<T, std::uint16_t> ? 65535
                                                         : 4000;
    const double lo = std::is_same_v<T, float> ? -1000 : 0;
    Scene<T> scene(w, h, lo, hi, static_cast<unsigned>(w * 131 + h * 7 + mask));
    ref = std::make_unique<ScalarRef>(w, h, mask, s);
    for (int f = 0; f < nframes; ++f) {
      frames.push_back(scene.frame(f));
      outs.emplace_back(w, h);
      ref->step(ConstView<T>(frames.back().data(), w, h), outs.back().view());
      const double pa = ref->mean(&detail::KalmanRowSums::p_a),
                   pb = ref->mean(&detail::KalmanRowSums::p_b);
      diag.push_back(
          {pa, pb, ref->mean(&detail::KalmanRowSums::k_a), ref->mean(&detail::KalmanRowSums::k_b)});
      diag_scale.push_back({pa, pb, ref->abs_k_a, ref->abs_k_b});
    }
  }

  // Runs the sequence through make_corrector("kalman", threads); returns the worst output
  // difference, failing the test at the first violation.
  double check(int threads, const std::string& what) const {
    auto k_owner = detail::make_corrector_any_window("kalman", w, h, params_for(mask, threads, s));
    Corrector& k = *k_owner;
    Frame<float> out(w, h);
    double worst = 0;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      k.process(ConstView<T>(frames[f].data(), w, h), out.view());
      const float* r = outs[f].data();
      for (std::size_t i = 0; i < out.pixels(); ++i) {
        const double d = std::fabs(static_cast<double>(out.data()[i]) - r[i]);
        worst = std::max(worst, d);
        if (kExact<T> ? out.data()[i] != r[i] : !(d < 1e-2)) {
          ADD_FAILURE() << what << " frame " << f << " pixel " << i << ": " << out.data()[i]
                        << " vs scalar " << r[i];
          return worst;
        }
      }
      // Row sums are float: the SIMD lanes and the scalar loop round differently, by at most
      // ~width·2⁻²⁴ of the sum of magnitudes.
      const Diagnostics dg = k.diagnostics();
      const double got[4] = {dg.get("mean-p-gain"), dg.get("mean-p-bias"), dg.get("mean-k-gain"),
                             dg.get("mean-k-bias")};
      const double tol = kExact<T> ? 2e-5 : 1e-4;
      for (int q = 0; q < 4; ++q)
        if (!(std::fabs(got[q] - diag[f][q]) <= tol * diag_scale[f][q])) {
          ADD_FAILURE() << what << " frame " << f << ": diagnostic " << q << " = " << got[q]
                        << " vs scalar " << diag[f][q];
          return worst;
        }
    }
    const CorrectorState st = k.state();
    const std::pair<ConstView<float>, const Frame<float>*> planes[] = {{st.gain, &ref->a},
                                                                       {st.bias, &ref->b},
                                                                       {st.p_gain, &ref->paa},
                                                                       {st.p_cross, &ref->pab},
                                                                       {st.p_bias, &ref->pbb}};
    for (const auto& [mine, theirs] : planes)
      for (std::size_t i = 0; i < theirs->pixels(); ++i) {
        const float m = mine.data[i], t = theirs->data()[i];
        const double d = std::fabs(static_cast<double>(m) - t) /
                         std::max(1.0, std::fabs(static_cast<double>(t)));
        if (kExact<T> ? m != t : !(d < 1e-4)) {
          ADD_FAILURE() << what << ": state differs at " << i << ": " << m << " vs " << t;
          return worst;
        }
      }
    return worst;
  }
};

const std::pair<int, int> kShapes[] = {{1, 1},   {3, 1},   {1, 5},  {7, 3},
                                       {33, 17}, {67, 45}, {129, 3}};

// Every shape × every mask 1..31 × every SIMD target this CPU supports × threads 1, 2, 3, over
// 50 frames, against the scalar reference.
template <class T>
void all_cases(const char* type) {
  const auto targets = detail::kalman_simd_targets();
  std::vector<double> worst(targets.size(), 0.0);
  for (const auto& [w, h] : kShapes)
    for (int mask = 1; mask <= 31; mask += 2) {
      const RefRun<T> run(w, h, mask, 50);
      for (std::size_t ti = 0; ti < targets.size(); ++ti) {
        ASSERT_TRUE(detail::kalman_force_simd_target(targets[ti]));
        ASSERT_EQ(detail::kalman_simd_target(), targets[ti]);
        for (int threads : {1, 2, 3}) {
          const std::string what = std::string(type) + " " + std::to_string(w) + "x" +
                                   std::to_string(h) + " mask " + std::to_string(mask) +
                                   " threads " + std::to_string(threads) + " target " + targets[ti];
          worst[ti] = std::max(worst[ti], run.check(threads, what));
          if (::testing::Test::HasFailure()) {
            detail::kalman_force_simd_target("");
            return;
          }
        }
      }
    }
  detail::kalman_force_simd_target("");
  for (std::size_t ti = 0; ti < targets.size(); ++ti)
    ::testing::Test::RecordProperty(std::string("max_out_diff_") + type + "_" + targets[ti],
                                    std::to_string(worst[ti]));
}

}  // namespace

TEST(KalmanSimd, DispatchPicksATarget) {
  const auto targets = detail::kalman_simd_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_EQ(detail::kalman_simd_target(), targets.front());
  RecordProperty("simd_target", detail::kalman_simd_target());
  EXPECT_FALSE(detail::kalman_force_simd_target("no-such-target"));
  detail::kalman_force_simd_target("");
}

TEST(KalmanSimd, U16MatchesScalarBitForBitEveryShapeMaskThreadsTarget) {
  all_cases<std::uint16_t>("u16");
}

TEST(KalmanSimd, U8MatchesScalarBitForBitEveryShapeMaskThreadsTarget) {
  all_cases<std::uint8_t>("u8");
}

TEST(KalmanSimd, F32MatchesScalarEveryShapeMaskThreadsTarget) { all_cases<float>("f32"); }

TEST(KalmanSimd, WideFramesAndLargeMasksMatchScalar) {
  // Rows of several vectors plus a tail, windows up to the largest mask (sums far above 2^24).
  for (int mask : {21, 63, 127}) {
    RefRun<std::uint16_t>(301, 70, mask, 20).check(2, "u16 301x70 mask " + std::to_string(mask));
    RefRun<float>(301, 70, mask, 20).check(2, "f32 301x70 mask " + std::to_string(mask));
  }
}

TEST(KalmanSimd, MatchesNaiveDoubleReference) {
  const int w = 67, h = 45, mask = 7;
  const FilterSetup s = setup_for<std::uint16_t>();
  Scene<std::uint16_t> scene(w, h, 0, 16383, 99);
  auto k_owner = make_corrector("kalman", w, h, params_for(mask, 3, s));
  Corrector& k = *k_owner;
  test::NaiveKalman ref(w, h, mask, s.alpha, s.beta, s.sa, s.sb, s.r, s.qa(), s.qb());
  Frame<float> out(w, h);
  double worst = 0;
  for (int f = 0; f < 300; ++f) {
    const auto y = scene.frame(f);
    k.process(ConstView<std::uint16_t>(y.data(), w, h), out.view());
    const auto r = ref.step(y);
    for (std::size_t i = 0; i < y.size(); ++i)
      worst = std::max(worst, std::fabs(out.data()[i] - r[i]));
    ASSERT_LT(worst, 0.5) << "frame " << f;
  }
  RecordProperty("max_abs_diff_dn", std::to_string(worst));
}

TEST(KalmanSimd, DiagnosticsIndependentOfThreads) {
  const int w = 97, h = 61;
  const FilterSetup s = setup_for<std::uint16_t>();
  Scene<std::uint16_t> scene(w, h, 0, 65535, 5);
  std::vector<std::unique_ptr<Corrector>> ks;
  for (int t : {1, 2, 3, 7}) ks.push_back(make_corrector("kalman", w, h, params_for(9, t, s)));
  Frame<float> out(w, h);
  for (int f = 0; f < 20; ++f) {
    const auto y = scene.frame(f);
    for (auto& k : ks) k->process(ConstView<std::uint16_t>(y.data(), w, h), out.view());
    const Diagnostics d0 = ks[0]->diagnostics();
    for (const auto& k : ks) {
      const Diagnostics d = k->diagnostics();
      EXPECT_EQ(d.get("mean-p-gain"), d0.get("mean-p-gain"));
      EXPECT_EQ(d.get("mean-p-bias"), d0.get("mean-p-bias"));
      EXPECT_EQ(d.get("mean-k-gain"), d0.get("mean-k-gain"));
      EXPECT_EQ(d.get("mean-k-bias"), d0.get("mean-k-bias"));
    }
  }
}

TEST(KalmanSimd, EveryMethodAllocatesNothingInAnyFrame) {
  // From frame 0 on (the frames that derive the "auto" parameters included): u16 input, and f32
  // input with non-finite samples for the bad-pixel stage, whose scratch is allocated once by
  // set_bad_pixels (here an empty map) before the first frame.
  const int w = 160, h = 96;
  Scene<std::uint16_t> scene(w, h, 0, 65535, 9);
  const auto y0 = scene.frame(0), y1 = scene.frame(1);
  std::vector<float> f0(y0.begin(), y0.end()), f1(y1.begin(), y1.end());
  f1[17] = std::numeric_limits<float>::quiet_NaN();
  Calibration cal{Frame<float>(w, h), Frame<float>(w, h)};
  std::fill(cal.gain.data(), cal.gain.data() + cal.gain.pixels(), 1.0f);
  MethodContext ctx;
  ctx.calibration = &cal;
  const std::vector<std::uint8_t> no_bad(static_cast<std::size_t>(w) * h, 0);
  struct Case {
    std::string method;
    ParamMap params;
  };
  std::vector<Case> cases;
  for (const MethodInfo& m : methods()) cases.push_back({m.name, {}});
  cases.push_back({"kalman", {{"threads", 1}}});
  cases.push_back({"kalman", {{"threads", 2}}});
  cases.push_back({"kalman-robust", {{"threads", 2}}});
  cases.push_back({"lms", {{"adaptive", 1}, {"four-neighbor", 0}}});
  for (const Case& k : cases) {
    for (bool f32 : {false, true}) {
      auto c = make_corrector(k.method, w, h, k.params, ctx);
      if (f32) c->set_bad_pixels(ConstView<std::uint8_t>(no_bad.data(), w, h));
      Frame<float> out(w, h);
      g_allocs = 0;
      g_count_allocs = true;
      for (int f = 0; f < 12; ++f) {
        if (f32)
          c->process(ConstView<float>((f & 1 ? f1 : f0).data(), w, h), out.view());
        else
          c->process(ConstView<std::uint16_t>((f & 1 ? y1 : y0).data(), w, h), out.view());
      }
      g_count_allocs = false;
      EXPECT_EQ(g_allocs.load(), 0)
          << k.method << (k.params.empty() ? "" : " (variant)") << (f32 ? " f32" : " u16");
    }
  }
}

TEST(KalmanSimd, LocalMeanEqualsBoxMean) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> d(0, 65535);
  for (const auto& [w, h] : {std::pair{1, 1}, {5, 3}, {33, 17}, {67, 45}, {129, 3}, {300, 9}}) {
    std::vector<std::uint16_t> f(static_cast<std::size_t>(w) * h);
    for (auto& v : f) v = static_cast<std::uint16_t>(d(rng));
    std::vector<float> ff(f.begin(), f.end());
    for (int r : {0, 1, 2, 5, 10, 15, 31, 63}) {
      detail::KalmanWorkspace ws(w, r);
      Frame<float> mine(w, h), ref(w, h), mine_f(w, h), ref_f(w, h);
      const ConstView<std::uint16_t> in(f.data(), w, h);
      // Two bands, to cover a band starting mid-frame.
      detail::kalman_local_mean(in, mine.view(), r, 0, h / 2, ws);
      detail::kalman_local_mean(in, mine.view(), r, h / 2, h, ws);
      box_mean(in, ref.view(), r);
      for (std::size_t i = 0; i < f.size(); ++i)
        ASSERT_EQ(mine.data()[i], ref.data()[i]) << w << "x" << h << " r=" << r << " i=" << i;
      detail::kalman_local_mean(ConstView<float>(ff.data(), w, h), mine_f.view(), r, 0, h, ws);
      box_mean(ConstView<float>(ff.data(), w, h), ref_f.view(), r);
      for (std::size_t i = 0; i < f.size(); ++i)
        ASSERT_NEAR(mine_f.data()[i], ref_f.data()[i], 1e-6 * ref_f.data()[i] + 1e-6);
    }
  }
}

TEST(KalmanSimd, ThreadPoolRunsEveryTaskOnceEveryJob) {
  for (int threads : {1, 2, 3, 5}) {
    detail::ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    std::vector<std::atomic<int>> hits(37);
    std::atomic<int> bad_who{0};
    for (int job = 0; job < 2000; ++job) {
      const int tasks = job % 37;
      auto f = [&](int t, int who) noexcept {
        hits[static_cast<std::size_t>(t)].fetch_add(1, std::memory_order_relaxed);
        if (who < 0 || who >= threads) bad_who.fetch_add(1);
      };
      pool.run(tasks, f);
      for (int t = 0; t < 37; ++t) {
        ASSERT_EQ(hits[static_cast<std::size_t>(t)].load(), t < tasks ? 1 : 0) << "job " << job;
        hits[static_cast<std::size_t>(t)] = 0;
      }
    }
    EXPECT_EQ(bad_who.load(), 0);
  }
}

TEST(KalmanSimd, StableOver1e5FramesWithDeadAndSaturatedPixels) {
  // 16-bit data, float32 state, small R: the regime where the textbook covariance update loses
  // positive definiteness. 16x16, 10^5 frames, a dead (0) and a saturated (65535) pixel.
  const int w = 16, h = 16, n = w * h, mask = 5;
  const int dead = 5 * w + 5, sat = 10 * w + 9;
  for (double rvar : {1.0, 100.0}) {
    KalmanParams p;
    p.mask = mask;
    p.alpha = 0.9999;
    p.beta = 0.9999;
    p.gain_sigma = 0.05;
    p.bias_sigma = 500;
    p.noise_var = rvar;
    p.threads = 1;
    auto k_owner = make_corrector("kalman", w, h, p);
    Corrector& k = *k_owner;
    std::mt19937 rng(11);
    std::normal_distribution<double> g(1.0, 0.05), b(0.0, 500.0);
    std::vector<double> gain(n), bias(n);
    for (int i = 0; i < n; ++i) {
      gain[i] = g(rng);
      bias[i] = b(rng);
    }
    std::vector<std::uint16_t> y(n);
    Frame<float> out(w, h);
    std::uint32_t lcg = 12345;
    double worst_neigh = 0;
    for (int f = 0; f < 100000; ++f) {
      const double level = 20000 + 12000 * std::sin(f * 0.0021) + 3000 * std::sin(f * 0.037);
      for (int yy = 0; yy < h; ++yy)
        for (int xx = 0; xx < w; ++xx) {
          const int i = yy * w + xx;
          lcg = lcg * 1664525u + 1013904223u;
          const double noise = (static_cast<double>(lcg >> 8) / 16777216.0 - 0.5) * 6.0;
          const double t = level * (1 + 0.1 * std::sin(0.4 * xx + 0.3 * yy + f * 0.01));
          y[i] = static_cast<std::uint16_t>(
              std::clamp(std::round(gain[i] * t + bias[i] + noise), 0.0, 65535.0));
        }
      y[dead] = 0;
      y[sat] = 65535;
      k.process(ConstView<std::uint16_t>(y.data(), w, h), out.view());
      for (int i = 0; i < n; ++i)
        ASSERT_TRUE(std::isfinite(out.data()[i]))
            << "R=" << rvar << " frame " << f << " pixel " << i;
      if (f % 97 == 0 || f == 99999) {
        const CorrectorState st = k.state();
        for (int i = 0; i < n; ++i) {
          const double a = st.p_gain.data[i], c = st.p_cross.data[i], bb = st.p_bias.data[i];
          ASSERT_TRUE(std::isfinite(st.gain.data[i]) && std::isfinite(st.bias.data[i]));
          ASSERT_GT(a, 0) << "R=" << rvar << " frame " << f << " pixel " << i;
          ASSERT_GT(bb, 0) << "R=" << rvar << " frame " << f << " pixel " << i;
          // det ≥ 0 up to float rounding of the products.
          ASSERT_GE(a * bb - c * c, -1e-5 * a * bb)
              << "R=" << rvar << " frame " << f << " pixel " << i;
        }
      }
      if (f >= 2000) {
        // Neighbours of the bad pixels: a stuck pixel shifts the local mean they see by up to
        // 65535/mask² DN, and their corrected output follows that mean, so their error is
        // bounded by that shift (plus a margin for the filter's lag), not by the stuck value.
        for (int bad : {dead, sat})
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (!dx && !dy) continue;
              const int i = bad + dy * w + dx;
              const double ideal = (y[i] - bias[i]) / gain[i];
              worst_neigh = std::max(worst_neigh, std::fabs(out.data()[i] - ideal));
            }
      }
    }
    EXPECT_LT(worst_neigh, 1.25 * 65535.0 / (mask * mask)) << "R=" << rvar;
    RecordProperty("neighbour_err_dn_R" + std::to_string(static_cast<int>(rvar)),
                   std::to_string(worst_neigh));
  }
}
