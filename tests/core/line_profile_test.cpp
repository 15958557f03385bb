// SPDX-License-Identifier: Apache-2.0
// The line-profile engine against a naive reference on odd shapes and borders, and its view
// counting against known answers: one view teaches nothing, differing views find the offsets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/line_profile.hpp"

using namespace irnuc::detail;

namespace {

// Naive: per line, the median along it of y minus its clipped box mean over 2r+1 lines.
void naive_profile(const std::vector<float>& y, int w, int h, bool columns, int r,
                   std::vector<float>& med) {
  const int lines = columns ? w : h, along = columns ? h : w;
  auto at = [&](int line, int j) {
    return columns ? y[static_cast<std::size_t>(j) * w + line]
                   : y[static_cast<std::size_t>(line) * w + j];
  };
  med.assign(static_cast<std::size_t>(lines), 0.0f);
  for (int i = 0; i < lines; ++i) {
    std::vector<float> v;
    for (int j = 0; j < along; ++j) {
      double s = 0;
      int n = 0;
      for (int k = std::max(i - r, 0); k <= std::min(i + r, lines - 1); ++k, ++n) s += at(k, j);
      v.push_back(at(i, j) - static_cast<float>(s / n));
    }
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    med[static_cast<std::size_t>(i)] = v[v.size() / 2];
  }
}

}  // namespace

TEST(LineProfile, MatchesTheNaiveProfileOnOddShapesAndBorders) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 40.0f);
  for (auto [w, h, r] : {std::tuple{13, 7, 2}, std::tuple{5, 11, 3}, std::tuple{17, 9, 20}}) {
    std::vector<float> y(static_cast<std::size_t>(w) * h);
    for (float& v : y) v = 1000.0f + g(rng);
    for (bool columns : {true, false}) {
      const int lines = columns ? w : h;
      std::vector<float> hp(y.size()), tmp, med(static_cast<std::size_t>(lines)), se(med.size());
      std::vector<double> acc;
      measure_line_profile(y.data(), w, h, columns, r, 1, hp.data(), tmp, acc, med.data(),
                           se.data());
      std::vector<float> want;
      naive_profile(y, w, h, columns, r, want);
      for (int i = 0; i < lines; ++i) {
        EXPECT_NEAR(med[i], want[i], 1e-3) << w << "x" << h << " r " << r << " line " << i;
        EXPECT_GT(se[i], 0.0f);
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
      y[static_cast<std::size_t>(yy) * w + x] = 500.0f + 2.0f * x + 3.0f * yy + p[x];
  std::vector<float> hp(y.size()), tmp, med(w), se(w);
  std::vector<double> acc;
  measure_line_profile(y.data(), w, h, true, 3, 1, hp.data(), tmp, acc, med.data(), se.data());
  // Column 20 keeps its offset less its share of the 7-column mean; a linear ramp has none.
  EXPECT_NEAR(med[20], 30.0f * 6.0f / 7.0f, 1e-3);
  EXPECT_NEAR(med[10], 0.0f, 1e-3);
  EXPECT_NEAR(med[18], -30.0f / 7.0f, 1e-3);
}

TEST(LineProfile, OneViewTeachesNothingDifferingViewsFindTheOffsets) {
  const int lines = 200;
  std::mt19937 rng(11);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<float> offset(lines);
  for (float& o : offset) o = 20.0f * g(rng);
  std::vector<float> scene(lines), med(lines), se(lines, 2.0f);
  for (float& s : scene) s = 15.0f * g(rng);
  LineProfile still, moving;
  still.resize(lines);
  moving.resize(lines);
  for (int t = 0; t < 400; ++t) {
    // The still camera: the same scene with 0.5 DN of noise on each line's median.
    for (int i = 0; i < lines; ++i) med[i] = offset[i] + scene[i] + 0.5f * g(rng);
    still.count_views(med.data(), se.data(), 64, 0, false);
    // The moving camera: a new, independent scene at each registered view.
    for (int i = 0; i < lines; ++i) med[i] = offset[i] + 15.0f * g(rng);
    moving.count_views(med.data(), se.data(), 64, 0, true);
  }
  EXPECT_EQ(still.estimate(8), 0.0);
  for (float v : still.value) EXPECT_EQ(v, 0.0f);
  moving.estimate(8);
  double mo = 0, err = 0;
  for (float o : offset) mo += o;
  mo /= lines;
  for (int i = 0; i < lines; ++i) err += std::pow(moving.value[i] - (offset[i] - mo), 2);
  // 64 views of a 15 DN scene: about 15/8 DN of error, against a 20 DN offset.
  EXPECT_LT(std::sqrt(err / lines), 3.0);
}

TEST(LineProfile, ValuesThatDifferByTheirErrorAreNewViewsOnlyWhenAsked) {
  LineProfile L;
  L.resize(1);
  const float se = 1.0f;
  for (int t = 0; t < 20; ++t) {
    const float m = static_cast<float>(10 * t);
    L.count_views(&m, &se, 64, 0, false);
  }
  EXPECT_EQ(L.count[0], 0.0f);
  for (int t = 0; t < 20; ++t) {
    const float m = static_cast<float>(10 * t);
    L.count_views(&m, &se, 64, 4, false);
  }
  EXPECT_EQ(L.count[0], 20.0f);
  const float same = 190.5f;
  L.count_views(&same, &se, 64, 4, false);
  EXPECT_EQ(L.count[0], 20.0f);
}
