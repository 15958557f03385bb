// SPDX-License-Identifier: Apache-2.0
// The line and shading least-squares systems against known answers: exact differences of a
// known profile or surface give it back (up to its mean), forgetting follows a change, a crafted
// system is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/line_solve.hpp"
#include "engine/shading_solve.hpp"

using namespace irnuc::detail;

namespace {

double rms_diff_centred(const std::vector<float>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(a.size());
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::pow(a[i] - ma - (b[i] - mb), 2);
  return std::sqrt(s / static_cast<double>(a.size()));
}

}  // namespace

TEST(LineSystem, ExactDifferencesGiveTheProfileBack) {
  for (int n : {1, 2, 7, 61, 200}) {
    std::mt19937 rng(static_cast<unsigned>(n));
    std::normal_distribution<double> g(0, 50);
    std::vector<double> truth(static_cast<std::size_t>(n));
    for (double& v : truth)
      v = g(rng) + 30 * std::sin(0.05 * static_cast<double>(&v - truth.data()));
    LineSystem sys;
    sys.resize(n, 16);
    std::vector<double> work;
    std::vector<float> c(static_cast<std::size_t>(n), 123.0f);
    if (n == 1) {
      EXPECT_FALSE(sys.solve(c.data(), 1e-9, work)) << "nothing kept";
      EXPECT_EQ(c[0], 123.0f);
      continue;
    }
    // Displacements 1 and 3 (co-prime: every line is linked to every other), both signs.
    for (int d : {1, -1, 3, -3, 5})
      for (int x = 0; x < n; ++x)
        if (x + d >= 0 && x + d < n && std::abs(d) <= sys.band)
          sys.add(x, d, truth[x] - truth[x + d], 1.0);
    ASSERT_TRUE(sys.solve(c.data(), 1e-9, work)) << n;
    double mean = 0;
    for (float v : c) mean += v;
    EXPECT_NEAR(mean / n, 0, 1e-3);
    EXPECT_LT(rms_diff_centred(c, truth), 1e-3) << n;
  }
}

TEST(LineSystem, AWideWaveFromShortPairsInOneSolve) {
  // A band 100 lines wide seen only through 1-line differences: the splitting update would need
  // thousands of pairs; the solution has it from one.
  const int n = 320;
  std::vector<double> truth(n);
  for (int x = 0; x < n; ++x) truth[x] = 60 * std::sin(2 * M_PI * x / 100.0);
  LineSystem sys;
  sys.resize(n, 64);
  for (int x = 0; x + 1 < n; ++x) sys.add(x, 1, truth[x] - truth[x + 1], 1.0);
  std::vector<double> work;
  std::vector<float> c(n);
  ASSERT_TRUE(sys.solve(c.data(), 1e-6, work));
  EXPECT_LT(rms_diff_centred(c, truth), 0.5);
}

TEST(LineSystem, ForgettingFollowsAChangeAndACraftedSystemIsRefused) {
  const int n = 40;
  LineSystem sys;
  sys.resize(n, 4);
  std::vector<double> work;
  std::vector<float> c(n);
  double num = 0, den = 0;
  for (int round = 0; round < 60; ++round) {
    sys.decay(0.9);
    num *= 0.9;
    den *= 0.9;
    const double step = round < 30 ? 10.0 : -10.0;  // a ramp that reverses
    for (int x = 0; x + 1 < n; ++x) sys.add(x, 1, -step, 1.0);
    num += step;
    den += 1;
  }
  ASSERT_TRUE(sys.solve(c.data(), 1e-9, work));
  // The forgotten mean of the steps: the last 30 rounds outweigh the first by 1/0.9^30.
  EXPECT_NEAR(num / den, -9.19, 0.01);
  for (int x = 0; x + 1 < n; ++x) EXPECT_NEAR(c[x + 1] - c[x], num / den, 1e-3);
  sys.clear();
  EXPECT_FALSE(sys.solve(c.data(), 1e-3, work)) << "nothing kept";
  // Not positive definite: a negative diagonal.
  sys.add(0, 1, 5.0, 1.0);
  sys.a[0] = -1;
  std::vector<float> before = c;
  EXPECT_FALSE(sys.solve(c.data(), 1e-3, work));
  EXPECT_EQ(c, before);
  // Positive definite, but asking for an offset no real pattern has (beyond 2^36 DN).
  sys.clear();
  sys.add(0, 1, 1e12, 1.0);
  EXPECT_FALSE(sys.solve(c.data(), 1e-3, work));
  EXPECT_EQ(c, before);
}

TEST(ShadingSystem, BlockDifferencesOfABilinearSurfaceGiveItBack) {
  for (auto [w, h, cell] : {std::tuple{64, 48, 16}, std::tuple{37, 29, 8}, std::tuple{9, 9, 8}}) {
    ShadingSystem sys;
    sys.resize(w, h, cell);
    ASSERT_GE(sys.gx, 2);
    ASSERT_GE(sys.gy, 2);
    ASSERT_GE((sys.gx - 1) * sys.cell, w - 1);
    ASSERT_GE((sys.gy - 1) * sys.cell, h - 1);
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0, 40);
    std::vector<float> truth(static_cast<std::size_t>(sys.k));
    for (float& v : truth) v = static_cast<float>(g(rng));
    // Point constraints (the value of a bilinear surface at a point) over displacements that
    // link every node with its neighbours in both axes.
    for (int dy : {-3, 0, 2})
      for (int dx : {-2, 0, 3}) {
        if (dx == 0 && dy == 0) continue;
        for (int y = 0; y < h; y += 2)
          for (int x = 0; x < w; x += 2) {
            if (x + dx < 0 || x + dx >= w || y + dy < 0 || y + dy >= h) continue;
            const double t =
                sys.value(truth.data(), x, y) - sys.value(truth.data(), x + dx, y + dy);
            sys.add(x, y, dx, dy, t, 1.0);
          }
      }
    std::vector<double> work, want(truth.begin(), truth.end());
    std::vector<float> theta(static_cast<std::size_t>(sys.k));
    ASSERT_TRUE(sys.solve(theta.data(), 1e-10, work)) << w << "x" << h;
    EXPECT_LT(rms_diff_centred(theta, want), 1e-2) << w << "x" << h;
    // The rendering is the bilinear value everywhere, the borders included.
    std::vector<float> plane(static_cast<std::size_t>(w) * h);
    sys.render(theta.data(), plane.data(), 0, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        ASSERT_NEAR(plane[static_cast<std::size_t>(y) * w + x], sys.value(theta.data(), x, y), 1e-3)
            << x << "," << y;
  }
}

TEST(ShadingSystem, ACraftedSystemIsRefused) {
  ShadingSystem sys;
  sys.resize(32, 32, 16);
  std::vector<double> work;
  std::vector<float> theta(static_cast<std::size_t>(sys.k), 1.0f);
  EXPECT_FALSE(sys.solve(theta.data(), 1e-4, work)) << "nothing kept";
  sys.add(8, 8, 4, 0, 3.0, 1.0);
  sys.a[0] = -1e6;
  EXPECT_FALSE(sys.solve(theta.data(), 1e-4, work));
  for (float v : theta) EXPECT_EQ(v, 1.0f);
}
