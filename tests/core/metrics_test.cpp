// SPDX-License-Identifier: Apache-2.0
// Metrics against hand-worked answers on tiny images, invariances, strided views and a naive
// windowed-UQI reference.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "irnuc/error.hpp"
#include "irnuc/metrics.hpp"

using namespace irnuc;

namespace {

// A small owned image built from a row-major list.
struct Img {
  int w, h;
  std::vector<float> v;
  Img(int w_, int h_, std::vector<float> vals) : w(w_), h(h_), v(std::move(vals)) {}
  ConstView<float> view() const { return {v.data(), w, h}; }
};

// Q of one window by the textbook two-pass formulas, with the documented 0/0 rule.
double naive_q(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  double va = 0, vb = 0, c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    va += (a[i] - ma) * (a[i] - ma);
    vb += (b[i] - mb) * (b[i] - mb);
    c += (a[i] - ma) * (b[i] - mb);
  }
  const double n1 = std::max(n - 1, 1.0);
  va /= n1;
  vb /= n1;
  c /= n1;
  const double lum = (ma * ma + mb * mb) == 0 ? 1 : 2 * ma * mb / (ma * ma + mb * mb);
  const double cs = (va + vb) == 0 ? 1 : 2 * c / (va + vb);
  return lum * cs;
}

// UQI by direct O(n·w²) evaluation of every window.
double naive_uqi(ConstView<float> t, ConstView<float> c, int win) {
  double s = 0;
  int count = 0;
  for (int y0 = 0; y0 + win <= t.height; ++y0)
    for (int x0 = 0; x0 + win <= t.width; ++x0) {
      std::vector<double> a, b;
      for (int y = y0; y < y0 + win; ++y)
        for (int x = x0; x < x0 + win; ++x) {
          a.push_back(t(x, y));
          b.push_back(c(x, y));
        }
      s += naive_q(a, b);
      ++count;
    }
  return s / count;
}

Img random_img(int w, int h, unsigned seed, float lo = 1000, float hi = 5000) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(static_cast<std::size_t>(w) * h);
  for (auto& x : v) x = d(rng);
  return Img(w, h, std::move(v));
}

}  // namespace

// truth [1 2; 3 4], test [2 2; 3 2]: differences −1, 0, 0, 2, Σd² = 5, n = 4.
// rmse = sqrt(5/4) = 1.118033988749895; eq. 8: sqrt(5)/4 = 0.5590169943749475;
// psnr(peak 10) = 10·log10(100/1.25) = 10·log10(80) = 19.030899869919434 dB.
TEST(Metrics, RmseRmsePaperPsnrHandWorked) {
  const Img t(2, 2, {1, 2, 3, 4}), c(2, 2, {2, 2, 3, 2});
  EXPECT_NEAR(rmse(t.view(), c.view()), 1.118033988749895, 1e-15);
  EXPECT_NEAR(rmse_paper(t.view(), c.view()), 0.5590169943749475, 1e-15);
  EXPECT_NEAR(psnr(t.view(), c.view(), 10), 19.030899869919434, 1e-12);
}

// t = (1 2 3 4), c = 2t: m_t = 2.5, m_c = 5, var_t = 5/3, var_c = 20/3, cov = 10/3.
// Luminance 2·2.5·5/(6.25+25) = 0.8, contrast·structure 2·(10/3)/(25/3) = 0.8, Q = 0.64.
// c = t + 1: m_c = 3.5, structure 1, luminance 2·2.5·3.5/(6.25+12.25) = 35/37.
TEST(Metrics, QIndexHandWorked) {
  const Img t(4, 1, {1, 2, 3, 4});
  EXPECT_NEAR(q_index(t.view(), Img(4, 1, {2, 4, 6, 8}).view()), 0.64, 1e-15);
  EXPECT_NEAR(q_index(t.view(), Img(4, 1, {2, 3, 4, 5}).view()), 35.0 / 37.0, 1e-15);
  EXPECT_DOUBLE_EQ(q_index(t.view(), t.view()), 1.0);
}

// Degenerate cases: both constant and equal → 1; constants 2 and 4 → luminance only,
// 2·2·4/(4+16) = 0.8; one constant → 0; both zero-mean: t = (−1 1 −1 1), c = 2t, var_t = 4/3,
// var_c = 16/3, cov = 8/3 → luminance factor taken as 1, structure (16/3)/(20/3) = 0.8.
TEST(Metrics, QIndexDegenerateCases) {
  const Img k5(4, 1, {5, 5, 5, 5}), k2(4, 1, {2, 2, 2, 2}), k4(4, 1, {4, 4, 4, 4});
  EXPECT_EQ(q_index(k5.view(), k5.view()), 1.0);
  EXPECT_NEAR(q_index(k2.view(), k4.view()), 0.8, 1e-15);
  EXPECT_EQ(q_index(Img(4, 1, {1, 2, 3, 4}).view(), Img(4, 1, {3, 3, 3, 3}).view()), 0.0);
  EXPECT_NEAR(q_index(Img(4, 1, {-1, 1, -1, 1}).view(), Img(4, 1, {-2, 2, -2, 2}).view()), 0.8,
              1e-15);
  const Img zero(2, 2, {0, 0, 0, 0});
  EXPECT_EQ(q_index(zero.view(), zero.view()), 1.0);
  // One pixel: constant by definition.
  EXPECT_NEAR(q_index(Img(1, 1, {2}).view(), Img(1, 1, {4}).view()), 0.8, 1e-15);
}

// 3×3 t = [1 2 3; 4 5 6; 7 8 9], window 2 → 4 windows with means 3, 4, 6, 7. For c = t + 1
// every window keeps its variance and covariance (structure 1) and the luminance is
// 2m(m+1)/(m²+(m+1)²): 24/25, 40/41, 84/85, 112/113; mean 0.978748873173271.
// For c = 2t every window scores 0.8 · 0.8 = 0.64.
TEST(Metrics, UqiHandWorked) {
  const Img t(3, 3, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  const Img off(3, 3, {2, 3, 4, 5, 6, 7, 8, 9, 10});
  const Img dbl(3, 3, {2, 4, 6, 8, 10, 12, 14, 16, 18});
  EXPECT_NEAR(uqi(t.view(), off.view(), 2), 0.978748873173271, 1e-13);
  EXPECT_NEAR(uqi(t.view(), dbl.view(), 2), 0.64, 1e-13);
  EXPECT_NEAR(uqi(t.view(), t.view(), 2), 1.0, 1e-13);
  // Window 3 = the whole image = q_index.
  EXPECT_NEAR(uqi(t.view(), off.view(), 3), q_index(t.view(), off.view()), 1e-13);
}

// t = [5 5 1; 5 5 1; 2 2 2], c = t + 1, window 2. Top-left window is constant in both
// (5 vs 6): luminance only, 60/61. Top-right (5 1 5 1), means 3/4: 24/25. Bottom-left
// (5 5 2 2), means 3.5/4.5: 63/65. Bottom-right (5 1 2 2), means 2.5/3.5: 35/37.
// Mean 0.9646958181384411. (These sums are exact in double; the random-image test below is
// the one where a rounding-noise variance in a flat window would show.)
TEST(Metrics, UqiConstantWindowsAreExact) {
  const Img t(3, 3, {5, 5, 1, 5, 5, 1, 2, 2, 2});
  const Img c(3, 3, {6, 6, 2, 6, 6, 2, 3, 3, 3});
  EXPECT_NEAR(uqi(t.view(), c.view(), 2), 0.9646958181384411, 1e-13);
  EXPECT_DOUBLE_EQ(uqi(t.view(), t.view(), 2), 1.0);
  // Large values with an offset of 1: a constant window scores its luminance factor alone.
  const Img tk(2, 2, {40000.5f, 40000.5f, 40000.5f, 40000.5f});
  const Img ck(2, 2, {40001.5f, 40001.5f, 40001.5f, 40001.5f});
  EXPECT_DOUBLE_EQ(uqi(tk.view(), ck.view(), 2),
                   2.0 * 40000.5 * 40001.5 / (40000.5 * 40000.5 + 40001.5 * 40001.5));
  const Img tb(3, 3, {40000.5f, 40000.5f, 1, 40000.5f, 40000.5f, 1, 2, 2, 2});
  const Img cb(3, 3, {40001.5f, 40001.5f, 2, 40001.5f, 40001.5f, 2, 3, 3, 3});
  EXPECT_NEAR(uqi(tb.view(), cb.view(), 2), naive_uqi(tb.view(), cb.view(), 2), 1e-12);
}

TEST(Metrics, UqiMatchesNaiveOnRandomImage) {
  Img t = random_img(23, 17, 11), c = random_img(23, 17, 12);
  // Make c partly correlated with t, and add flat patches (constant in one or both images).
  for (std::size_t i = 0; i < t.v.size(); ++i) c.v[i] = 0.7f * t.v[i] + 0.3f * c.v[i];
  for (int y = 2; y < 11; ++y)
    for (int x = 3; x < 12; ++x) {
      t.v[static_cast<std::size_t>(y) * 23 + x] = 3000;
      if (x < 9) c.v[static_cast<std::size_t>(y) * 23 + x] = 3100;
    }
  for (int win : {1, 2, 3, 8, 17}) {
    EXPECT_NEAR(uqi(t.view(), c.view(), win), naive_uqi(t.view(), c.view(), win), 1e-10)
        << "window " << win;
  }
  EXPECT_NEAR(uqi(t.view(), t.view()), 1.0, 1e-12);
}

TEST(Metrics, IdenticalImages) {
  const Img t = random_img(16, 12, 3);
  EXPECT_EQ(rmse(t.view(), t.view()), 0.0);
  EXPECT_EQ(rmse_paper(t.view(), t.view()), 0.0);
  EXPECT_NEAR(q_index(t.view(), t.view()), 1.0, 1e-14);
  EXPECT_NEAR(uqi(t.view(), t.view()), 1.0, 1e-12);
  EXPECT_EQ(psnr(t.view(), t.view(), 65535), std::numeric_limits<double>::infinity());
}

// A constant offset d gives rmse = d and psnr = 20·log10(peak/d); scaling by 2 gives Q = 0.64
// (luminance 0.8 × structure 0.8) for any non-constant image and window.
TEST(Metrics, OffsetAndScale) {
  const Img t = random_img(20, 20, 5);
  Img off = t, dbl = t;
  for (auto& v : off.v) v += 8;
  for (auto& v : dbl.v) v *= 2;
  EXPECT_NEAR(rmse(t.view(), off.view()), 8, 1e-3);
  EXPECT_NEAR(rmse_paper(t.view(), off.view()), 8.0 / 20, 1e-4);
  EXPECT_NEAR(psnr(t.view(), off.view(), 1000), 20 * std::log10(1000.0 / 8), 1e-3);
  EXPECT_NEAR(q_index(t.view(), dbl.view()), 0.64, 1e-12);
  EXPECT_NEAR(uqi(t.view(), dbl.view()), 0.64, 1e-10);
  EXPECT_LT(q_index(t.view(), off.view()), 1.0);
  EXPECT_GT(q_index(t.view(), off.view()), 0.999);
}

// f = [1 2; 3 5]: horizontal |2−1| + |5−3| = 3, vertical |3−1| + |5−2| = 5, Σ|f| = 11 → 8/11.
// f = (1 3 2 2) (4×1): horizontal 2 + 1 + 0 = 3, no vertical pairs, Σ|f| = 8 → 3/8.
TEST(Metrics, RoughnessHandWorked) {
  EXPECT_NEAR(roughness(Img(2, 2, {1, 2, 3, 5}).view()), 8.0 / 11, 1e-15);
  EXPECT_NEAR(roughness(Img(4, 1, {1, 3, 2, 2}).view()), 3.0 / 8, 1e-15);
  EXPECT_NEAR(roughness(Img(1, 4, {1, 3, 2, 2}).view()), 3.0 / 8, 1e-15);
  EXPECT_NEAR(roughness(Img(2, 2, {-1, 1, 1, -1}).view()), 8.0 / 4, 1e-15);
  EXPECT_EQ(roughness(Img(3, 2, {7, 7, 7, 7, 7, 7}).view()), 0.0);
  EXPECT_EQ(roughness(Img(2, 2, {0, 0, 0, 0}).view()), 0.0);
}

// 4×1 (1 3 2 2): the column means are the values; every clipped 9-tap window covers all four
// columns, mean 2; residuals (−1 1 0 0), N−1 std sqrt(2/3). One row: row noise 0.
// 10×2 with column means (0 0 0 0 0 10 0 0 0 0): clipped windows [0,4] [0,5] [0,6] [0,7]
// [0,8] [1,9] [2,9] [3,9] [4,9] [5,9] average 0, 10/6, 10/7, 10/8, 10/9, 10/9, 10/8, 10/7,
// 10/6, 10/5; residuals (0 −5/3 −10/7 −5/4 −10/9 80/9 −5/4 −10/7 −5/3 −2), whose N−1 std is
// 3.2687190930687566.
TEST(Metrics, ColumnAndRowNoiseHandWorked) {
  const Img a(4, 1, {1, 3, 2, 2});
  EXPECT_NEAR(column_noise(a.view()), std::sqrt(2.0 / 3), 1e-15);
  EXPECT_EQ(row_noise(a.view()), 0.0);
  EXPECT_NEAR(row_noise(Img(1, 4, {1, 3, 2, 2}).view()), std::sqrt(2.0 / 3), 1e-15);
  std::vector<float> v(20, 0.0f);
  v[5] = 4;    // row 0, column 5
  v[15] = 16;  // row 1, column 5: column mean 10
  const Img spike(10, 2, v);
  EXPECT_NEAR(column_noise(spike.view()), 3.2687190930687566, 1e-13);
  // Row means 0.4 and 1.6 (two rows, both windows cover both): residuals ∓0.6, std 0.6·√2.
  EXPECT_NEAR(row_noise(spike.view()), 0.6 * std::sqrt(2.0), 1e-6);
}

// Column stripes of std 10 DN are measured as ≈ 10·sqrt(8/9)-ish; a smooth horizontal ramp of
// slope s leaves only the clipped-end residuals ∓2s, ∓1.5s, ∓s, ∓0.5s: std s·sqrt(15/(w−1));
// a vertical ramp (all column means equal) gives exactly 0.
TEST(Metrics, ColumnNoiseStripesVersusRamp) {
  const int w = 64, h = 48;
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, 10);
  std::vector<double> stripe(w);
  for (auto& s : stripe) s = n(rng);
  std::vector<float> st(static_cast<std::size_t>(w) * h), hr(st.size()), vr(st.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      hr[i] = 20000 + 0.5f * static_cast<float>(x);
      vr[i] = 20000 + 3.0f * static_cast<float>(y);
      st[i] = 20000 + static_cast<float>(stripe[x]);
    }
  const double stripes = column_noise(Img(w, h, st).view());
  EXPECT_GT(stripes, 7);
  EXPECT_LT(stripes, 13);
  EXPECT_NEAR(column_noise(Img(w, h, hr).view()), 0.5 * std::sqrt(15.0 / (w - 1)), 1e-3);
  EXPECT_NEAR(column_noise(Img(w, h, vr).view()), 0.0, 1e-9);
  EXPECT_NEAR(row_noise(Img(w, h, st).view()), 0.0, 1e-9);
  EXPECT_NEAR(row_noise(Img(w, h, hr).view()), 0.0, 1e-9);
}

// Every metric reads a strided view like the equivalent contiguous image (NaN in the padding
// would poison any sum that strays into it).
TEST(Metrics, StridedViews) {
  const Img t = random_img(9, 7, 21), c = random_img(9, 7, 22);
  const int stride = 13;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> tb(static_cast<std::size_t>(stride) * 7, nan), cb(tb.size(), nan);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) {
      tb[static_cast<std::size_t>(y) * stride + x] = t.v[static_cast<std::size_t>(y) * 9 + x];
      cb[static_cast<std::size_t>(y) * stride + x] = c.v[static_cast<std::size_t>(y) * 9 + x];
    }
  const ConstView<float> ts(tb.data(), 9, 7, stride), cs(cb.data(), 9, 7, stride);
  EXPECT_DOUBLE_EQ(rmse(ts, cs), rmse(t.view(), c.view()));
  EXPECT_DOUBLE_EQ(rmse_paper(ts, cs), rmse_paper(t.view(), c.view()));
  EXPECT_DOUBLE_EQ(q_index(ts, cs), q_index(t.view(), c.view()));
  EXPECT_DOUBLE_EQ(uqi(ts, cs, 4), uqi(t.view(), c.view(), 4));
  EXPECT_DOUBLE_EQ(psnr(ts, cs, 100), psnr(t.view(), c.view(), 100));
  EXPECT_DOUBLE_EQ(roughness(cs), roughness(c.view()));
  EXPECT_DOUBLE_EQ(column_noise(cs), column_noise(c.view()));
  EXPECT_DOUBLE_EQ(row_noise(cs), row_noise(c.view()));
  EXPECT_NEAR(uqi(ts, cs, 4), naive_uqi(t.view(), c.view(), 4), 1e-10);
}

TEST(Metrics, FrameMetricsBundle) {
  const Img t = random_img(12, 10, 31), c = random_img(12, 10, 32);
  const ConstView<float> tv = t.view();
  const FrameMetrics m = frame_metrics(&tv, c.view(), 4095);
  EXPECT_EQ(m.rmse, rmse(tv, c.view()));
  EXPECT_EQ(m.rmse_paper, rmse_paper(tv, c.view()));
  EXPECT_EQ(m.q, q_index(tv, c.view()));
  EXPECT_EQ(m.uqi, uqi(tv, c.view(), 8));
  EXPECT_EQ(m.psnr, psnr(tv, c.view(), 4095));
  EXPECT_EQ(m.roughness, roughness(c.view()));
  EXPECT_EQ(m.colnoise, column_noise(c.view()));
  EXPECT_EQ(m.rownoise, row_noise(c.view()));

  const FrameMetrics n = frame_metrics(nullptr, c.view(), 0);  // peak unused without truth
  EXPECT_TRUE(std::isnan(n.rmse) && std::isnan(n.rmse_paper) && std::isnan(n.q) &&
              std::isnan(n.uqi) && std::isnan(n.psnr));
  EXPECT_EQ(n.roughness, m.roughness);
  EXPECT_EQ(n.colnoise, m.colnoise);
  EXPECT_EQ(n.rownoise, m.rownoise);

  const Img small = random_img(6, 5, 33);
  const ConstView<float> sv = small.view();
  const FrameMetrics s = frame_metrics(&sv, sv, 100);
  EXPECT_TRUE(std::isnan(s.uqi));  // smaller than the 8×8 window
  EXPECT_EQ(s.rmse, 0.0);
}

TEST(Metrics, BadArguments) {
  const Img a(3, 2, {1, 2, 3, 4, 5, 6}), b(2, 3, {1, 2, 3, 4, 5, 6});
  EXPECT_THROW(rmse(a.view(), b.view()), InvalidArgument);
  EXPECT_THROW(rmse_paper(a.view(), b.view()), InvalidArgument);
  EXPECT_THROW(q_index(a.view(), b.view()), InvalidArgument);
  EXPECT_THROW(uqi(a.view(), b.view(), 2), InvalidArgument);
  EXPECT_THROW(psnr(a.view(), b.view(), 10), InvalidArgument);
  const ConstView<float> av = a.view();
  EXPECT_THROW(frame_metrics(&av, b.view(), 10), InvalidArgument);
  EXPECT_THROW(uqi(a.view(), a.view(), 0), InvalidArgument);
  EXPECT_THROW(uqi(a.view(), a.view(), 3), InvalidArgument);  // larger than the height
  EXPECT_THROW(psnr(a.view(), a.view(), 0), InvalidArgument);
  EXPECT_THROW(psnr(a.view(), a.view(), std::numeric_limits<double>::infinity()), InvalidArgument);
  EXPECT_THROW(roughness(ConstView<float>()), InvalidArgument);
  EXPECT_THROW(column_noise(ConstView<float>()), InvalidArgument);
  EXPECT_THROW(rmse(ConstView<float>(), ConstView<float>()), InvalidArgument);
  try {
    rmse(a.view(), b.view());
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("3x2"), std::string::npos) << e.what();
  }
}

// The metric table addresses every FrameMetrics field once, with the function its needs call
// for, and frame_metrics() computes each entry with it.
TEST(Metrics, TableCoversEveryFieldOnce) {
  const auto table = metric_table();
  ASSERT_EQ(table.size(), sizeof(FrameMetrics) / sizeof(double));
  std::vector<std::string> names;
  FrameMetrics probe{};
  for (std::size_t k = 0; k < table.size(); ++k) {
    const MetricSpec& s = table[k];
    const std::string name = s.name;
    ASSERT_FALSE(name.empty());
    for (const char ch : name) EXPECT_TRUE((ch >= 'a' && ch <= 'z') || ch == '_') << name;
    for (const auto& n : names) EXPECT_NE(n, name);
    names.push_back(name);
    EXPECT_EQ(find_metric(name), &s);
    // Entries in field order: the k-th entry writes the k-th double of the struct.
    probe.*s.field = static_cast<double>(k + 1);
    EXPECT_EQ(reinterpret_cast<const double*>(&probe)[k], static_cast<double>(k + 1)) << name;
    const bool wants_truth = s.needs == MetricNeeds::truth && !s.temporal;
    const bool alone = s.needs == MetricNeeds::none && !s.temporal;
    EXPECT_EQ(s.with_truth != nullptr, wants_truth) << name;
    EXPECT_EQ(s.alone != nullptr, alone) << name;
    if (s.over) {
      EXPECT_NE(find_metric(s.over), nullptr) << name;
    }
    if (*s.compare) {
      EXPECT_TRUE(s.in_compare) << name;
    }
  }
  EXPECT_EQ(find_metric("no such metric"), nullptr);

  const Img t = random_img(12, 10, 41), c = random_img(12, 10, 42);
  const ConstView<float> tv = t.view();
  const FrameMetrics m = frame_metrics(&tv, c.view(), 4095);
  const FrameMetrics n = frame_metrics(nullptr, c.view(), 4095);
  for (const MetricSpec& s : table) {
    if (s.with_truth) {
      EXPECT_EQ(metric_value(m, s), s.with_truth(tv, c.view(), MetricArgs{4095, 8, true}));
      EXPECT_TRUE(std::isnan(metric_value(n, s))) << s.name;
    } else if (s.alone) {
      EXPECT_EQ(metric_value(m, s), s.alone(c.view())) << s.name;
      EXPECT_EQ(metric_value(n, s), s.alone(c.view())) << s.name;
    } else {
      EXPECT_TRUE(std::isnan(metric_value(m, s))) << s.name;  // streamed, not per frame
    }
  }
}

// Each role is held by exactly one metric, of the kind the role's consumers (the verdict, the
// convergence of compare, its frame picks) read it as, and every metric has a term for prose.
TEST(Metrics, EveryRoleIsHeldOnceByAMetricOfItsKind) {
  const MetricRole roles[] = {MetricRole::truth_error, MetricRole::truth_match, MetricRole::texture,
                              MetricRole::stripes,     MetricRole::detail,      MetricRole::leak};
  for (const MetricRole r : roles) {
    int holders = 0;
    for (const MetricSpec& s : metric_table()) holders += s.role == r;
    EXPECT_EQ(holders, 1) << static_cast<int>(r);
    EXPECT_EQ(metric_of_role(r).role, r);
  }
  EXPECT_THROW(metric_of_role(MetricRole::none), InvalidArgument);
  const MetricSpec& err = metric_of_role(MetricRole::truth_error);
  EXPECT_EQ(err.needs, MetricNeeds::truth);
  EXPECT_EQ(err.better, MetricBetter::lower);
  EXPECT_NE(*err.compare, '\0');  // the verdict's winner key
  const MetricSpec& match = metric_of_role(MetricRole::truth_match);
  EXPECT_EQ(match.needs, MetricNeeds::truth);
  EXPECT_EQ(match.better, MetricBetter::higher);
  for (const MetricRole r : {MetricRole::texture, MetricRole::stripes}) {
    EXPECT_EQ(metric_of_role(r).needs, MetricNeeds::none);
    EXPECT_EQ(metric_of_role(r).better, MetricBetter::lower);
    EXPECT_FALSE(metric_of_role(r).temporal);
  }
  EXPECT_STREQ(metric_of_role(MetricRole::stripes).unit, "DN");  // VerdictRules::few_stripes_dn
  const MetricSpec& detail = metric_of_role(MetricRole::detail);
  EXPECT_EQ(detail.better, MetricBetter::near_raw);
  EXPECT_TRUE(detail.temporal);
  const MetricSpec& leak = metric_of_role(MetricRole::leak);
  EXPECT_EQ(leak.needs, MetricNeeds::raw);
  ASSERT_NE(leak.over, nullptr);
  EXPECT_STREQ(leak.over, detail.name);  // the verdict reads it over the raw's detail
  for (const MetricSpec* s : {&detail, &leak}) EXPECT_NE(*s->compare, '\0') << s->name;
  for (const MetricSpec& s : metric_table()) {
    ASSERT_NE(s.term, nullptr) << s.name;
    EXPECT_NE(*s.term, '\0') << s.name;
    if (*s.demo) {
      // "WORD first" fits the column.
      EXPECT_GE(s.demo_width, static_cast<int>(std::string(s.demo).size()) + 6) << s.name;
      EXPECT_GE(s.demo_decimals, 0) << s.name;
    }
  }
}
