// SPDX-License-Identifier: Apache-2.0
// The clipped window-sum engine against a naive reference: sums and sums of squares on every
// SIMD target and at one lane, odd shapes, 1×1, 1×N, N×1, frames smaller than the window, every
// radius edge case, bands starting mid-frame; and its users box_mean, local_variance,
// box_mean_plane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/rival_filters.hpp"
#include "engine/window_sums.hpp"
#include "irnuc/boxmean.hpp"

using namespace irnuc;

namespace {

// Σ f and Σ f² over the clipped window of every pixel, four nested loops in long double (exact
// for integer samples).
template <class T>
void naive_sums(const std::vector<T>& f, int w, int h, int r, std::vector<long double>& s,
                std::vector<long double>& q, std::vector<int>& n) {
  s.assign(f.size(), 0.0L);
  q.assign(f.size(), 0.0L);
  n.assign(f.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
        for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
          const long double v = f[static_cast<std::size_t>(yy) * w + xx];
          s[i] += v;
          q[i] += v * v;
          ++n[i];
        }
    }
}

template <class T>
std::vector<T> random_frame(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<T> f(static_cast<std::size_t>(w) * h);
  if constexpr (std::is_same_v<T, float>) {
    std::uniform_real_distribution<float> d(-3000.0f, 70000.0f);
    for (auto& v : f) v = d(rng);
  } else {
    std::uniform_int_distribution<int> d(0, std::numeric_limits<T>::max());
    for (auto& v : f) v = static_cast<T>(d(rng));
    f[0] = std::numeric_limits<T>::max();  // the largest sums: saturated samples
    f.back() = std::numeric_limits<T>::max();
  }
  return f;
}

const std::pair<int, int> kShapes[] = {{1, 1},  {1, 2},   {2, 1},   {1, 9},   {9, 1},  {1, 70},
                                       {70, 1}, {2, 3},   {3, 2},   {5, 5},   {7, 3},  {16, 16},
                                       {17, 4}, {33, 17}, {67, 45}, {129, 3}, {3, 129}};

// Radii for a w×h frame: 0, 1, 2, around each side (r = n−1 reaches the far border, r ≥ n the
// window is larger than the frame), and the integer maximum 63.
std::vector<int> radii(int w, int h) {
  std::vector<int> r = {0, 1, 2, 3, w - 2, w - 1, w, w + 1, h - 2, h - 1, h, h + 1, 2 * w, 63};
  r.erase(std::remove_if(r.begin(), r.end(), [](int v) { return v < 0 || v > 63; }), r.end());
  std::sort(r.begin(), r.end());
  r.erase(std::unique(r.begin(), r.end()), r.end());
  return r;
}

using Engine = void (*)(AnyConstView, int, int, int, detail::KalmanWorkspace&, double*,
                        double*) noexcept;

// Runs `engine` over the frame in `bands` bands (each restarting its window from the halo).
template <class T>
void run_engine(Engine engine, const std::vector<T>& f, int w, int h, int r, int bands,
                std::vector<double>& s, std::vector<double>& q) {
  detail::KalmanWorkspace ws(w, r, true);
  s.assign(f.size(), -1.0);
  q.assign(f.size(), -1.0);
  for (int b = 0; b < bands; ++b)
    engine(ConstView<T>(f.data(), w, h), r, b * h / bands, (b + 1) * h / bands, ws, s.data(),
           q.data());
}

template <class T>
void check_engine(Engine engine, const std::string& what) {
  constexpr bool kExact = !std::is_same_v<T, float>;
  for (const auto& [w, h] : kShapes)
    for (int r : radii(w, h)) {
      const auto f = random_frame<T>(w, h, static_cast<unsigned>(w * 977 + h * 31 + r));
      std::vector<long double> ns, nq;
      std::vector<int> nn;
      naive_sums(f, w, h, r, ns, nq, nn);
      for (int bands : {1, 2, 3}) {
        if (bands > h) continue;
        std::vector<double> s, q;
        run_engine(engine, f, w, h, r, bands, s, q);
        for (std::size_t i = 0; i < f.size(); ++i) {
          const std::string at = what + " " + std::to_string(w) + "x" + std::to_string(h) +
                                 " r=" + std::to_string(r) + " bands " + std::to_string(bands) +
                                 " i=" + std::to_string(i);
          if (kExact) {
            ASSERT_EQ(s[i], static_cast<double>(ns[i])) << at;
            ASSERT_EQ(q[i], static_cast<double>(nq[i])) << at;
          } else {
            // Double sums of at most 127² floats below 2¹⁷: relative error ≤ ~n·2⁻⁵³ of the
            // magnitude sum (the samples here can cancel, so bound by that, not by the sum).
            const long double mag = 70000.0L * nn[i], mag2 = 70000.0L * 70000.0L * nn[i];
            ASSERT_LE(std::fabs(static_cast<long double>(s[i]) - ns[i]), mag * 1e-13L) << at;
            ASSERT_LE(std::fabs(static_cast<long double>(q[i]) - nq[i]), mag2 * 1e-13L) << at;
          }
        }
      }
    }
}

template <class T>
void every_target(const char* type) {
  for (const auto& target : detail::kalman_simd_targets()) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    check_engine<T>(&detail::window_sums, std::string(type) + " " + target);
    if (::testing::Test::HasFatalFailure()) break;
  }
  detail::kalman_force_simd_target("");
}

}  // namespace

TEST(WindowSums, U8EveryTargetMatchesNaive) { every_target<std::uint8_t>("u8"); }
TEST(WindowSums, U16EveryTargetMatchesNaive) { every_target<std::uint16_t>("u16"); }
TEST(WindowSums, F32EveryTargetMatchesNaive) { every_target<float>("f32"); }

TEST(WindowSums, OneLaneMatchesNaive) {
  check_engine<std::uint8_t>(&detail::window_sums_scalar, "u8 one lane");
  check_engine<std::uint16_t>(&detail::window_sums_scalar, "u16 one lane");
  check_engine<float>(&detail::window_sums_scalar, "f32 one lane");
}

TEST(WindowSums, OneLaneEqualsEveryTargetBitForBitForIntegers) {
  for (const auto& target : detail::kalman_simd_targets()) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    for (const auto& [w, h] : kShapes)
      for (int r : radii(w, h)) {
        const auto f = random_frame<std::uint16_t>(w, h, static_cast<unsigned>(w + 7 * h + r));
        std::vector<double> s1, q1, s2, q2;
        run_engine(&detail::window_sums_scalar, f, w, h, r, 2 > h ? 1 : 2, s1, q1);
        run_engine(&detail::window_sums, f, w, h, r, 2 > h ? 1 : 2, s2, q2);
        ASSERT_EQ(s1, s2) << target << " " << w << "x" << h << " r=" << r;
        ASSERT_EQ(q1, q2) << target << " " << w << "x" << h << " r=" << r;
      }
  }
  detail::kalman_force_simd_target("");
}

// box_mean is float(Σ/count) with the exact integer sum (u8/u16) on every target.
TEST(WindowSums, BoxMeanIsTheRoundedQuotientOfTheExactSum) {
  for (const auto& target : detail::kalman_simd_targets()) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    for (const auto& [w, h] : kShapes)
      for (int r : radii(w, h)) {
        const auto f = random_frame<std::uint16_t>(w, h, static_cast<unsigned>(3 * w + h + r));
        std::vector<long double> ns, nq;
        std::vector<int> nn;
        naive_sums(f, w, h, r, ns, nq, nn);
        Frame<float> out(w, h);
        box_mean(ConstView<std::uint16_t>(f.data(), w, h), out.view(), r);
        for (std::size_t i = 0; i < f.size(); ++i)
          ASSERT_EQ(out.data()[i], static_cast<float>(static_cast<double>(ns[i]) / nn[i]))
              << target << " " << w << "x" << h << " r=" << r << " i=" << i;
      }
  }
  detail::kalman_force_simd_target("");
}

TEST(WindowSums, FloatBoxMeansAndLocalVarianceMatchNaive) {
  for (const auto& [w, h] : kShapes)
    for (int r : radii(w, h)) {
      const auto f = random_frame<float>(w, h, static_cast<unsigned>(5 * w + h + r));
      const auto u = random_frame<std::uint16_t>(w, h, static_cast<unsigned>(w + 5 * h + r));
      std::vector<long double> ns, nq, us, uq;
      std::vector<int> nn;
      naive_sums(f, w, h, r, ns, nq, nn);
      naive_sums(u, w, h, r, us, uq, nn);
      Frame<float> a(w, h), b(w, h), vf(w, h), vu(w, h);
      std::vector<double> col(static_cast<std::size_t>(w)), col2(col.size());
      box_mean(ConstView<float>(f.data(), w, h), a.view(), r);
      detail::box_mean_plane(f.data(), b.data(), w, h, r, col.data());
      detail::local_variance(ConstView<float>(f.data(), w, h), vf.data(), r, col.data(),
                             col2.data());
      detail::local_variance(ConstView<std::uint16_t>(u.data(), w, h), vu.data(), r, col.data(),
                             col2.data());
      for (std::size_t i = 0; i < f.size(); ++i) {
        const std::string at =
            std::to_string(w) + "x" + std::to_string(h) + " r=" + std::to_string(r);
        const long double m = ns[i] / nn[i];
        ASSERT_NEAR(a.data()[i], static_cast<double>(m), 1e-6 * 70000) << at;
        ASSERT_EQ(a.data()[i], b.data()[i]) << at;  // the same running order
        const long double var = std::max(nq[i] / nn[i] - m * m, 0.0L);
        ASSERT_NEAR(vf.data()[i], static_cast<double>(var), 1e-6 * 70000.0 * 70000.0) << at;
        const long double mu = us[i] / nn[i];
        const long double varu = std::max(uq[i] / nn[i] - mu * mu, 0.0L);
        ASSERT_NEAR(vu.data()[i], static_cast<double>(varu),
                    1e-6 * static_cast<double>(varu) + 1e-3)
            << at;
      }
    }
}

// The clipped, renormalised separable Gaussian against a naive 2-D sum, on odd shapes (narrower
// and shorter than the window too); every SIMD target gives the one-lane result bit for bit, and
// bands of rows (gaussian_rows_h then gaussian_rows_v) the whole plane's.
TEST(Gaussian, MatchesNaiveOnEveryTargetAndInBands) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3000.0f, 9000.0f);
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{1, 1}, {5, 3}, {17, 9}, {61, 23}, {131, 7}})
    for (int r : {1, 3, 9}) {
      std::vector<float> in(static_cast<std::size_t>(w) * h), tmp(in.size()), ref(in.size()),
          out(in.size());
      for (float& v : in) v = u(rng);
      const std::vector<float> taps = detail::gaussian_taps(r / 3.0, r);
      std::vector<double> naive(in.size());
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          double s = 0, ws = 0;
          for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
            for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
              const double g = static_cast<double>(taps[yy - y + r]) * taps[xx - x + r];
              s += g * in[static_cast<std::size_t>(yy) * w + xx];
              ws += g;
            }
          naive[static_cast<std::size_t>(y) * w + x] = s / ws;
        }
      ASSERT_TRUE(detail::kalman_force_simd_target(detail::kalman_simd_targets().back()));
      detail::gaussian_plane(in.data(), ref.data(), tmp.data(), w, h, taps.data(), r);
      const std::string at =
          std::to_string(w) + "x" + std::to_string(h) + " r=" + std::to_string(r);
      for (std::size_t i = 0; i < in.size(); ++i)
        ASSERT_NEAR(ref[i], naive[i], 1e-5 * 9000) << at << " i=" << i;
      for (const auto& target : detail::kalman_simd_targets()) {
        ASSERT_TRUE(detail::kalman_force_simd_target(target));
        detail::gaussian_plane(in.data(), out.data(), tmp.data(), w, h, taps.data(), r);
        ASSERT_EQ(out, ref) << at << " " << target;
        std::fill(out.begin(), out.end(), 0.0f);
        for (int y0 = 0; y0 < h; y0 += 4)
          detail::gaussian_rows_h(in.data(), tmp.data(), w, y0, std::min(h, y0 + 4), taps.data(),
                                  r);
        for (int y0 = 0; y0 < h; y0 += 4)
          detail::gaussian_rows_v(tmp.data(), out.data(), w, h, y0, std::min(h, y0 + 4),
                                  taps.data(), r);
        ASSERT_EQ(out, ref) << at << " bands " << target;
      }
      detail::kalman_force_simd_target("");
    }
}
