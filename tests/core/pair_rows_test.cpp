// SPDX-License-Identifier: Apache-2.0
// The structured method's per-row pair kernels and the registration high-pass's two passes
// against naive scalar references, bit for bit, on odd widths, NaNs and outliers, on every SIMD
// target this CPU supports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/pair_rows_simd.hpp"
#include "engine/rival_filters.hpp"

using namespace irnuc;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
const int kWidths[] = {1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 64, 67};

std::vector<float> noise(std::size_t n, std::mt19937& rng, float scale) {
  std::normal_distribution<float> g(0.0f, scale);
  std::vector<float> v(n);
  for (float& x : v) x = g(rng);
  return v;
}

// Residuals with NaN (outside a pair's overlap) and outliers.
std::vector<float> residuals(std::size_t n, std::mt19937& rng) {
  auto v = noise(n, rng, 10.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 7 == 3) v[i] = kNaN;
    if (i % 11 == 5) v[i] *= 40.0f;
  }
  return v;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

template <class F>
void on_every_target(F&& f) {
  for (const auto& target : detail::kalman_simd_targets()) {
    ASSERT_TRUE(detail::kalman_force_simd_target(target));
    SCOPED_TRACE(target);
    f();
  }
  detail::kalman_force_simd_target("");
}

}  // namespace

TEST(PairRows, SlopesMatchScalarBitForBit) {
  on_every_target([] {
    for (int w : kWidths) {
      std::mt19937 rng(static_cast<unsigned>(w));
      const auto u = noise(w + 2, rng, 50), c = noise(w + 2, rng, 50), d = noise(w + 2, rng, 50);
      const float hx = 0.17f, hy = -0.31f;
      std::vector<float> r(w + 2, 7.0f), qx(r), qy(r), er(r), eqx(r), eqy(r);
      const int x0 = 1, x1 = w + 1;
      for (int x = x0; x < x1; ++x) {
        const float sx = c[x + 1] - c[x - 1], sy = d[x] - u[x];
        er[x] = hx * sx + hy * sy;
        eqx[x] = 0.5f * sx;
        eqy[x] = 0.5f * sy;
      }
      detail::pair_slopes_row(u.data(), c.data(), d.data(), hx, hy, r.data(), qx.data(), qy.data(),
                              x0, x1);
      EXPECT_TRUE(same_bits(r, er) && same_bits(qx, eqx) && same_bits(qy, eqy)) << "w " << w;
    }
  });
}

TEST(PairRows, WeighMatchesScalarBitForBit) {
  on_every_target([] {
    for (int w : kWidths) {
      std::mt19937 rng(static_cast<unsigned>(100 + w));
      auto e = residuals(w, rng), q = noise(w, rng, 30);
      for (float& v : q) v *= v;
      auto cs = noise(w, rng, 1), cc = noise(w, rng, 1);
      auto ee = e, eq = q, ecs = cs, ecc = cc;
      const float lim = 25.0f, kq = 0.003f;
      std::vector<float> ps(8, 0.5f), pc(8, 0.25f), eps(ps), epc(pc);
      for (int x = 0; x < w; ++x) {
        const float v = ee[x];
        const bool ok = std::fabs(v) <= lim;
        const float wv = 1.0f / (1.0f + kq * eq[x]);
        eq[x] = wv;
        const float vm = ok ? wv * v : 0.0f, k = ok ? wv : 0.0f;
        ecs[x] += vm;
        ecc[x] += k;
        const int j = x < w / 8 * 8 ? x % 8 : 0;
        eps[j] += vm;
        epc[j] += k;
        ee[x] = ok ? v : kNaN;
      }
      detail::pair_weigh_row(e.data(), q.data(), lim, kq, cs.data(), cc.data(), ps.data(),
                             pc.data(), w);
      // NaN bits differ only in payload: compare NaN-ness, then the numbers' bits.
      for (int x = 0; x < w; ++x) {
        EXPECT_EQ(std::isnan(e[x]), std::isnan(ee[x])) << "w " << w << " x " << x;
        if (!std::isnan(e[x])) {
          EXPECT_EQ(e[x], ee[x]);
        }
      }
      EXPECT_TRUE(same_bits(q, eq) && same_bits(cs, ecs) && same_bits(cc, ecc)) << "w " << w;
      EXPECT_TRUE(same_bits(ps, eps) && same_bits(pc, epc)) << "w " << w;
    }
  });
}

TEST(PairRows, UpdateMatchesScalarWithAndWithoutLevel) {
  on_every_target([] {
    for (int w : kWidths) {
      std::mt19937 rng(static_cast<unsigned>(200 + w));
      const auto e = residuals(w, rng), wt = noise(w, rng, 1), cf = noise(w, rng, 3);
      const auto u = noise(w, rng, 400);
      for (const bool level : {false, true}) {
        const float r = 1.25f, g = 0.0625f, lvl = 37.5f;
        std::vector<float> o(w, 9.0f), eo(o);
        const int x0 = w > 2 ? 1 : 0, x1 = w;
        for (int x = x0; x < x1; ++x) {
          float t = g * wt[x] * (e[x] - r - cf[x]);
          if (level) t = t * (u[x] - lvl);
          eo[x] = e[x] == e[x] ? t : 0.0f;
        }
        detail::pair_update_row(e.data(), wt.data(), cf.data(), r, g, level ? u.data() : nullptr,
                                lvl, o.data(), x0, x1);
        EXPECT_TRUE(same_bits(o, eo)) << "w " << w << " level " << level;
      }
    }
  });
}

TEST(PairRows, ResidualMatchesScalarWithAndWithoutGain) {
  on_every_target([] {
    for (int w : kWidths) {
      std::mt19937 rng(static_cast<unsigned>(300 + w));
      std::vector<std::vector<float>> v;
      for (int k = 0; k < 14; ++k) v.push_back(noise(w, rng, k < 2 ? 2000.0f : 20.0f));
      const float dr = 3.5f, lvl = 1500.0f;
      for (const bool gain : {false, true}) {
        std::vector<float> e(w, 1.0f), q(e), ee(e), eq(e);
        const int x0 = 0, x1 = w;
        for (int x = x0; x < x1; ++x) {
          float t = (v[0][x] - v[1][x] - v[2][x]) - (v[3][x] - v[4][x]) - (v[5][x] - v[6][x]) - dr -
                    (v[7][x] - v[8][x]);
          if (gain) t -= (v[11][x] - v[12][x]) * (v[13][x] - lvl);
          ee[x] = t;
          eq[x] = v[9][x] * v[9][x] + v[10][x] * v[10][x];
        }
        detail::pair_residual_row(v[0].data(), v[1].data(), v[2].data(), v[3].data(), v[4].data(),
                                  v[5].data(), v[6].data(), dr, v[7].data(), v[8].data(),
                                  v[9].data(), v[10].data(), gain ? v[11].data() : nullptr,
                                  gain ? v[12].data() : nullptr, gain ? v[13].data() : nullptr, lvl,
                                  e.data(), q.data(), x0, x1);
        EXPECT_TRUE(same_bits(e, ee) && same_bits(q, eq)) << "w " << w << " gain " << gain;
      }
    }
  });
}

TEST(PairRows, ResidualShiftSumsAreFourPartialSumsOnEveryTarget) {
  on_every_target([] {
    for (int w : kWidths) {
      std::mt19937 rng(static_cast<unsigned>(400 + w));
      const auto e = residuals(w + 3, rng), qx = noise(w + 3, rng, 5), qy = noise(w + 3, rng, 5);
      const float lim = 25.0f;
      const int x0 = 3, x1 = w + 3;
      double acc[20], ref[20];
      for (int k = 0; k < 20; ++k) acc[k] = ref[k] = 0.125 * k;
      double plain[5] = {};
      for (int k = 0; k < 5; ++k)
        plain[k] =
            0.125 * (4 * k) + 0.125 * (4 * k + 1) + 0.125 * (4 * k + 2) + 0.125 * (4 * k + 3);
      for (int x = x0; x < x1; ++x) {
        const bool ok = std::fabs(e[x]) <= lim;
        const double gx = ok ? qx[x] : 0.0, gy = ok ? qy[x] : 0.0, v = ok ? e[x] : 0.0;
        const double t[5] = {gx * gx, gy * gy, gx * gy, gx * v, gy * v};
        for (int k = 0; k < 5; ++k) {
          ref[4 * k + (x - x0) % 4] += t[k];
          plain[k] += t[k];
        }
      }
      detail::residual_shift_row_sums(e.data(), qx.data(), qy.data(), lim, x0, x1, acc);
      for (int k = 0; k < 20; ++k) EXPECT_EQ(acc[k], ref[k]) << "w " << w << " k " << k;
      for (int k = 0; k < 5; ++k) {
        const double s = (acc[4 * k] + acc[4 * k + 1]) + (acc[4 * k + 2] + acc[4 * k + 3]);
        EXPECT_NEAR(s, plain[k], 1e-9 * (1 + std::fabs(plain[k]))) << "w " << w << " k " << k;
      }
    }
  });
}

TEST(PairRows, HighPassBandsAreTheImageLessBoxMeanPlane) {
  // The two passes (seeds down column strips, then bands) give in − box_mean_plane(in) bit for
  // bit, whatever the strips, the band height and the radius (wider than the frame too).
  // 300 columns: the seeds' running sums go in chunks of 256.
  const std::pair<int, int> shapes[] = {{1, 1}, {5, 3}, {17, 40}, {67, 33}, {300, 37}};
  on_every_target([&] {
    for (auto [w, h] : shapes)
      for (int r : {0, 1, 4, 16, 90})
        for (int every : {1, 4, 16}) {
          std::mt19937 rng(static_cast<unsigned>(w * 1000 + h + r));
          const auto in = noise(static_cast<std::size_t>(w) * h, rng, 300);
          std::vector<float> mean(in.size());
          std::vector<double> colsum(static_cast<std::size_t>(w));
          detail::box_mean_plane(in.data(), mean.data(), w, h, r, colsum.data());
          std::vector<float> expect(in.size());
          for (std::size_t i = 0; i < in.size(); ++i) expect[i] = in[i] - mean[i];
          const int bands = (h + every - 1) / every;
          std::vector<double> seeds(static_cast<std::size_t>(bands) * w, -1.0);
          const int strip = w > 100 ? 270 : 13;
          for (int x0 = 0; x0 < w; x0 += strip)
            detail::box_mean_column_seeds(in.data(), seeds.data(), w, h, r, every, x0,
                                          std::min(w, x0 + strip));
          std::vector<float> out(in.size(), kNaN);
          std::vector<double> cols(static_cast<std::size_t>(every) * w), sums(5u * w);
          for (int b = bands - 1; b >= 0; --b)  // any order
            detail::box_mean_subtract_band(
                in.data(), seeds.data() + static_cast<std::size_t>(b) * w, out.data(), w, h, r,
                b * every, std::min(h, (b + 1) * every), cols.data(), sums.data());
          EXPECT_TRUE(same_bits(out, expect)) << w << "x" << h << " r " << r << " every " << every;
        }
  });
}

TEST(PairRows, AppliedRowAndGainMatchScalar) {
  on_every_target([] {
    for (int w : kWidths) {
      std::mt19937 rng(static_cast<unsigned>(500 + w));
      const auto cx = noise(w, rng, 30), ga = noise(w, rng, 20), gb = noise(w, rng, 20);
      const auto sa = noise(w, rng, 40), sb = noise(w, rng, 40);
      const float r = -2.75f, wg = 0.375f, ws = 0.4375f;
      std::vector<float> a(w), ea(w);
      for (int x = 0; x < w; ++x) ea[x] = r + cx[x] + wg * (ga[x] + gb[x]) + ws * (sa[x] + sb[x]);
      detail::applied_row(r, cx.data(), wg, ga.data(), gb.data(), ws, sa.data(), sb.data(),
                          a.data(), w);
      EXPECT_TRUE(same_bits(a, ea)) << "w " << w;
      // Gains past both bounds.
      const auto aa = noise(w, rng, 8), ab = noise(w, rng, 8);
      std::vector<float> g(w), eg(w);
      for (int x = 0; x < w; ++x) eg[x] = 1.0f + std::clamp(0.5f * (aa[x] + ab[x]), -0.9f, 9.0f);
      detail::applied_gain(0.5f, aa.data(), ab.data(), -0.9f, 9.0f, g.data(),
                           static_cast<std::size_t>(w));
      EXPECT_TRUE(same_bits(g, eg)) << "w " << w;
    }
  });
}

TEST(PairRows, PlaneUpdateMatchesScalarAndSumsInFourPartialSums) {
  on_every_target([] {
    for (int w : kWidths)
      for (const bool sub_first : {false, true})
        for (const bool paired : {false, true})
          for (int dx : {-5, -1, 0, 2, 40}) {
            std::mt19937 rng(static_cast<unsigned>(600 + w + dx));
            auto g = noise(w, rng, 50);
            const auto a = noise(w, rng, 3), b = noise(w, rng, 3);
            const int lo = paired ? std::max(0, dx) : w, hi = paired ? std::min(w, w + dx) : w;
            auto eg = g;
            for (int x = 0; x < w; ++x) {
              const float bx = x >= lo && x < hi ? b[x - dx] : 0.0f;
              eg[x] = sub_first ? (eg[x] - bx) + a[x] : (eg[x] + a[x]) - bx;
            }
            double s[4] = {};
            int x = 0;
            for (; x + 4 <= w; x += 4)
              for (int j = 0; j < 4; ++j) s[j] += eg[x + j];
            for (; x < w; ++x) s[0] += eg[x];
            const double esum = (s[0] + s[1]) + (s[2] + s[3]);
            const double sum = detail::plane_update_row(
                g.data(), a.data(), paired ? b.data() - dx : nullptr, lo, hi, sub_first, w);
            EXPECT_TRUE(same_bits(g, eg)) << "w " << w << " dx " << dx;
            EXPECT_EQ(sum, esum) << "w " << w << " dx " << dx;
          }
  });
}

TEST(PairRows, SumFloatsIsFourPartialSumsOnEveryTarget) {
  on_every_target([] {
    for (int n : {0, 1, 3, 4, 5, 17, 1000, 1001}) {
      std::mt19937 rng(static_cast<unsigned>(700 + n));
      const auto v = noise(static_cast<std::size_t>(n), rng, 1000);
      double s[4] = {};
      int i = 0;
      for (; i + 4 <= n; i += 4)
        for (int j = 0; j < 4; ++j) s[j] += v[i + j];
      for (; i < n; ++i) s[0] += v[i];
      EXPECT_EQ(detail::sum_floats(v.data(), static_cast<std::size_t>(n)),
                (s[0] + s[1]) + (s[2] + s[3]))
          << "n " << n;
    }
  });
}
