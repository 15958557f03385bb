// SPDX-License-Identifier: Apache-2.0
// The line-profile engine against a naive reference on odd shapes and borders, and its estimate
// against worked answers: a still scene is no evidence, a strong line pattern is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/line_profile.hpp"
#include "engine/rival_filters.hpp"

using namespace irnuc::detail;

namespace {

// Naive: per line, of y minus its clipped box mean over 2r+1 lines, along the line: the median,
// the robust scale (1.4826 · MAD) and the mean clipped to median ± 2.5·max(scale, floor).
struct Naive {
  std::vector<float> med, scale, cmean;
};
float naive_median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
Naive naive_profile(const std::vector<float>& y, int w, int h, bool columns, int r) {
  const int lines = columns ? w : h, along = columns ? h : w;
  auto at = [&](int line, int j) {
    return columns ? y[static_cast<std::size_t>(j) * w + line]
                   : y[static_cast<std::size_t>(line) * w + j];
  };
  Naive n;
  std::vector<std::vector<float>> hp(static_cast<std::size_t>(lines));
  for (int i = 0; i < lines; ++i) {
    for (int j = 0; j < along; ++j) {
      double s = 0;
      int c = 0;
      for (int k = std::max(i - r, 0); k <= std::min(i + r, lines - 1); ++k, ++c) s += at(k, j);
      hp[i].push_back(at(i, j) - static_cast<float>(s / c));
    }
    const float m = naive_median(hp[i]);
    std::vector<float> dev;
    for (float v : hp[i]) dev.push_back(std::fabs(v - m));
    n.med.push_back(m);
    n.scale.push_back(1.4826f * naive_median(dev));
  }
  const float floor = naive_median(n.scale);
  for (int i = 0; i < lines; ++i) {
    const float s = std::max(n.scale[i], floor);
    double t = 0;
    for (float v : hp[i]) t += std::clamp(v, n.med[i] - 2.5f * s, n.med[i] + 2.5f * s);
    n.cmean.push_back(static_cast<float>(t / along));
  }
  return n;
}

struct Measured {
  std::vector<float> med, se, scale, cmean, cse;
};
Measured measure(const std::vector<float>& y, int w, int h, bool columns, int r) {
  const auto lines = static_cast<std::size_t>(columns ? w : h);
  Measured m{std::vector<float>(lines), std::vector<float>(lines), std::vector<float>(lines),
             std::vector<float>(lines), std::vector<float>(lines)};
  std::vector<float> samples(y.size()), tmp;
  std::vector<double> acc;
  measure_line_profile(y.data(), w, h, columns, r, 1, samples.data(), tmp, acc, m.med.data(),
                       m.se.data(), m.scale.data(), m.cmean.data(), m.cse.data());
  return m;
}

// Adds the same measurement n times: value v ± e for every line, alternating in sign.
void add_alternating(LineProfile& L, float v, float e, int n, double memory) {
  std::vector<float> val(static_cast<std::size_t>(L.lines)), err(val.size(), e);
  for (int i = 0; i < L.lines; ++i) val[i] = i % 2 ? -v : v;
  for (int k = 0; k < n; ++k) L.add(val.data(), err.data(), val.data(), err.data(), memory);
}

}  // namespace

TEST(LineProfile, MatchesTheNaiveProfileOnOddShapesAndBorders) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 40.0f);
  for (auto [w, h, r] : {std::tuple{13, 7, 2}, std::tuple{5, 11, 3}, std::tuple{17, 9, 20}}) {
    std::vector<float> y(static_cast<std::size_t>(w) * h);
    for (float& v : y) v = 1000.0f + g(rng);
    // A few outliers, so that the clipping matters.
    for (std::size_t k = 0; k < y.size(); k += 7) y[k] += 900.0f;
    for (bool columns : {true, false}) {
      const int lines = columns ? w : h, along = columns ? h : w;
      const Measured m = measure(y, w, h, columns, r);
      const Naive want = naive_profile(y, w, h, columns, r);
      for (int i = 0; i < lines; ++i) {
        const std::string at = std::to_string(w) + "x" + std::to_string(h) + " r " +
                               std::to_string(r) + " line " + std::to_string(i);
        EXPECT_NEAR(m.med[i], want.med[i], 1e-3) << at;
        EXPECT_NEAR(m.scale[i], want.scale[i], 1e-3) << at;
        EXPECT_NEAR(m.cmean[i], want.cmean[i], 1e-3) << at;
        EXPECT_NEAR(m.se[i],
                    std::max(1.2533f * want.scale[i] / std::sqrt(static_cast<float>(along)), 1e-3f),
                    1e-4)
            << at;
        EXPECT_GT(m.cse[i], 0.0f);
      }
    }
  }
}

TEST(LineProfile, AColumnOffsetPassesAndASmoothSceneDoesNot) {
  const int w = 40, h = 60;
  std::vector<float> y(static_cast<std::size_t>(w) * h);
  std::vector<float> p(w, 0.0f);
  p[20] = 30.0f;
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x < w; ++x)
      y[static_cast<std::size_t>(yy) * w + x] =
          500.0f + 2.0f * static_cast<float>(x) + 3.0f * static_cast<float>(yy) + p[x];
  const Measured m = measure(y, w, h, true, 3);
  // Column 20 keeps its offset less its share of the 7-column mean; a linear ramp has none.
  EXPECT_NEAR(m.med[20], 30.0f * 6.0f / 7.0f, 1e-3);
  EXPECT_NEAR(m.med[10], 0.0f, 1e-3);
  EXPECT_NEAR(m.med[18], -30.0f / 7.0f, 1e-3);
  // Every sample of a line alike: the clipped mean is the median.
  EXPECT_NEAR(m.cmean[20], m.med[20], 1e-3);
}

TEST(LineProfile, AStillSceneIsNoEvidenceAStrongLinePatternIs) {
  const int lines = 200;
  std::mt19937 rng(11);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<float> offset(lines), scene(lines), val(lines), err(lines);
  for (float& o : offset) o = 20.0f * g(rng);
  for (float& s : scene) s = 15.0f * g(rng);
  LineProfile still, striped;
  still.resize(lines);
  striped.resize(lines);
  for (int t = 0; t < 100; ++t) {
    // A still camera's scene: its lines' profile as large as the texture's own error along
    // them, the same at every frame but for 0.5 DN of noise.
    for (int i = 0; i < lines; ++i) val[i] = scene[i] + 0.5f * g(rng);
    std::fill(err.begin(), err.end(), 15.0f);
    still.add(val.data(), err.data(), val.data(), err.data(), 64);
    // Column offsets ten times their error.
    for (int i = 0; i < lines; ++i) val[i] = offset[i] + 2.0f * g(rng);
    std::fill(err.begin(), err.end(), 2.0f);
    striped.add(val.data(), err.data(), val.data(), err.data(), 64);
  }
  EXPECT_EQ(still.estimate(4, 5), 0.0);
  EXPECT_LT(still.evidence, 2.0);
  for (float v : still.value) EXPECT_EQ(v, 0.0f);
  striped.estimate(4, 5);
  EXPECT_GT(striped.evidence, 7.0);
  double mo = 0, e = 0;
  for (float o : offset) mo += o;
  mo /= lines;
  for (int i = 0; i < lines; ++i) e += std::pow(striped.value[i] - (offset[i] - mo), 2);
  // The 2 DN error does not average away (it may be the scene's) and the shrinkage takes the
  // lines within twice it: a few DN against 20 DN offsets.
  EXPECT_LT(std::sqrt(e / lines), 3.0);
}

TEST(LineProfile, EvidenceWeightAndShrinkageFollowTheirFormulas) {
  // Eleven lines: five at −6 DN, one at 0, five at +6, each with a 1 DN error, never changing.
  // The median is 0 and the MAD 6: Z = 1.4826 · 6 / 1 = 8.8956 standard errors. At the
  // threshold Z − 1 the weight is 0.5, and each line is shrunk by 1 − 4·1²/6²: ±6 · 0.5 · 8/9.
  LineProfile L;
  L.resize(11);
  std::vector<float> val(11), err(11, 1.0f);
  for (int i = 0; i < 11; ++i) val[i] = i < 5 ? -6.0f : i == 5 ? 0.0f : 6.0f;
  const double z = 1.4826 * 6;
  for (int k = 0; k < 3; ++k) L.add(val.data(), err.data(), val.data(), err.data(), 64);
  EXPECT_EQ(L.estimate(4, 5), 0.0);  // three frames, four needed
  L.add(val.data(), err.data(), val.data(), err.data(), 64);
  L.estimate(4, z - 1);
  EXPECT_NEAR(L.evidence, z, 1e-4);
  for (int i = 0; i < 11; ++i) EXPECT_NEAR(L.value[i], val[i] * 0.5 * 8.0 / 9.0, 1e-4) << i;
  EXPECT_NEAR(L.estimate(4, z - 2), std::sqrt(10.0 / 11.0) * 6 * 8.0 / 9.0, 1e-4);  // weight 1
  EXPECT_EQ(L.estimate(4, z), 0.0);
}

TEST(LineProfile, AFewSceneLinesFarOutAreNoEvidenceAndNoOffset) {
  // A still scene with no pattern but three poles spanning the frame (500 DN, errors 10 DN
  // like every line's): the RMS of the lines stands 11 errors out, their robust spread does
  // not.
  const int lines = 200;
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<float> val(lines), err(lines, 10.0f);
  for (float& v : val) v = 10.0f * g(rng);
  for (int i : {50, 51, 52}) val[i] = 500.0f;
  LineProfile poles;
  poles.resize(lines);
  for (int k = 0; k < 10; ++k) poles.add(val.data(), err.data(), val.data(), err.data(), 64);
  EXPECT_EQ(poles.estimate(4, 5), 0.0);
  EXPECT_LT(poles.evidence, 2.0);
  // The same poles in a camera with a strong line pattern (σ 100 DN): the pattern applies,
  // the poles (9 of its robust std away) do not.
  LineProfile both;
  both.resize(lines);
  for (int i = 0; i < lines; ++i) val[i] = 100.0f * g(rng);
  for (int i : {50, 51, 52}) val[i] = 1500.0f;
  for (int k = 0; k < 10; ++k) both.add(val.data(), err.data(), val.data(), err.data(), 64);
  both.estimate(4, 5);
  EXPECT_GT(both.evidence, 7.0);
  // Expected: every other line shrunk by its 10 DN error (1 − 4·10²/v², at most 6 robust std
  // out, weight 1), the poles 0, then the mean over the lines taken out.
  std::vector<double> want(lines, 0.0);
  double mean = 0;
  for (int i = 0; i < lines; ++i) {
    if (i < 50 || i > 52)
      want[i] = val[i] * std::max(0.0, 1.0 - 4.0 * 100.0 / (double(val[i]) * val[i]));
    mean += want[i];
  }
  mean /= lines;
  for (int i = 0; i < lines; ++i) EXPECT_NEAR(both.value[i], want[i] - mean, 0.05) << i;
}

TEST(LineProfile, ForgettingFollowsADrift) {
  // Memory 4: the count stays at 4 and a new value weighs 1/4 against 3/4 of the past.
  LineProfile L;
  L.resize(2);
  add_alternating(L, 10, 0.1f, 100, 4);
  EXPECT_EQ(L.count, 4.0);
  add_alternating(L, -10, 0.1f, 1, 4);
  EXPECT_EQ(L.count, 4.0);
  // sum 40·3/4 − 10 = 20 over 4 frames: 5 (line 0), and −5 (line 1).
  EXPECT_NEAR(L.sum[0] / L.count, 5.0, 1e-4);
  EXPECT_NEAR(L.msum[1] / L.count, -5.0, 1e-4);
}

TEST(LineProfile, MediansAndSpreadsAreNthElementsOnesWithTiesAndAnyCount) {
  // line_medians sorts each line once and reads the MAD outward from the median: the values
  // must be those of two nth_element medians (median_inplace), also with ties (quantised
  // samples), -0 and +0, an even or odd count and one sample.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> q(-6, 6);
  std::normal_distribution<float> nd(0.0f, 20.0f);
  const hwy::Sorter sort;
  for (int count : {1, 2, 3, 8, 31, 255, 256}) {
    const int lines = 9;
    std::vector<float> samples(static_cast<std::size_t>(count) * lines);
    for (int i = 0; i < lines; ++i)
      for (int k = 0; k < count; ++k)
        samples[static_cast<std::size_t>(i) * count + k] =
            i % 3 == 0 ? static_cast<float>(q(rng))
                       : (i % 3 == 1 ? nd(rng) : (k % 2 ? -0.0f : 0.0f));
    std::vector<float> tmp, med(lines), scale(lines), se(lines);
    tmp.reserve(static_cast<std::size_t>(count));
    line_medians(samples.data(), count, 0, lines, tmp, sort, med.data(), scale.data(), se.data());
    for (int i = 0; i < lines; ++i) {
      std::vector<float> v(samples.begin() + static_cast<std::ptrdiff_t>(i) * count,
                           samples.begin() + static_cast<std::ptrdiff_t>(i + 1) * count);
      const float m = median_inplace(v.data(), v.size());
      for (float& t : v) t = std::fabs(t - m);
      const float s = 1.4826f * median_inplace(v.data(), v.size());
      EXPECT_EQ(med[i], m) << "count " << count << ", line " << i;
      EXPECT_EQ(scale[i], s) << "count " << count << ", line " << i;
    }
  }
}
