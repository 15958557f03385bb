// SPDX-License-Identifier: Apache-2.0
// The registration's Gauss-Newton sums against a naive double loop on odd shapes, offsets and
// clips, and the same bits on every SIMD target this CPU supports.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/mr_register_simd.hpp"

using namespace irnuc;

namespace {

struct Sums {
  double s[6];
  long long used;
};

Sums naive(const std::vector<float>& p, const std::vector<float>& c, int w, int gx0, int gx1,
           int gy0, int gy1, int nx, int ny, const double* wt, double clip) {
  Sums r{{0, 0, 0, 0, 0, 0}, 0};
  for (int y = gy0; y < gy1; ++y)
    for (int x = gx0; x < gx1; ++x) {
      const auto at = [&](const std::vector<float>& v, int xx, int yy) {
        return static_cast<double>(v[static_cast<std::size_t>(yy) * w + xx]);
      };
      const double pw = wt[0] * at(p, x + nx, y + ny) + wt[1] * at(p, x + nx + 1, y + ny) +
                        wt[2] * at(p, x + nx, y + ny + 1) + wt[3] * at(p, x + nx + 1, y + ny + 1);
      const double res = at(c, x, y) - pw;
      if (std::fabs(res) > clip) continue;
      const double gx = 0.5 * (at(c, x + 1, y) - at(c, x - 1, y));
      const double gy = 0.5 * (at(c, x, y + 1) - at(c, x, y - 1));
      const double t[6] = {gx * gx, gx * gy, gy * gy, gx * res, gy * res, std::fabs(res)};
      for (int k = 0; k < 6; ++k) r.s[k] += t[k];
      ++r.used;
    }
  return r;
}

}  // namespace

TEST(RegistrationSums, MatchTheNaiveLoopAndAreTheSameOnEveryTarget) {
  std::mt19937 rng(11);
  std::normal_distribution<float> nd(0.0f, 40.0f);
  const auto targets = detail::kalman_simd_targets();
  ASSERT_FALSE(targets.empty());
  int cases = 0;
  for (int w : {9, 17, 40, 77}) {
    const int h = w / 2 + 7;
    std::vector<float> p(static_cast<std::size_t>(w) * h), c(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double x = static_cast<double>(i % w), y = static_cast<double>(i / w);
      p[i] = static_cast<float>(100 * std::sin(0.3 * x) * std::cos(0.2 * y)) + nd(rng);
      c[i] = static_cast<float>(100 * std::sin(0.3 * x + 0.4) * std::cos(0.2 * y + 0.1)) + nd(rng);
    }
    for (int nx : {-2, 0, 1})
      for (int ny : {-1, 0, 2})
        for (double clip : {std::numeric_limits<double>::infinity(), 60.0}) {
          const double fx = 0.3, fy = 0.7;
          const double wt[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
          const int gx0 = std::max(1, 1 - nx), gx1 = std::min(w - 1, w - 2 - nx);
          const int gy0 = std::max(1, 1 - ny), gy1 = std::min(h - 1, h - 2 - ny);
          if (gx1 <= gx0 || gy1 <= gy0) continue;
          const Sums want = naive(p, c, w, gx0, gx1, gy0, gy1, nx, ny, wt, clip);
          std::vector<Sums> got(targets.size());
          for (std::size_t t = 0; t < targets.size(); ++t) {
            ASSERT_TRUE(detail::kalman_force_simd_target(targets[t]));
            detail::lk_sums(p.data(), c.data(), w, gx0, gx1, gy0, gy1, nx, ny, wt, clip, got[t].s,
                            got[t].used);
          }
          detail::kalman_force_simd_target("");
          const std::string at = std::to_string(w) + "x" + std::to_string(h) + " shift " +
                                 std::to_string(nx) + "," + std::to_string(ny) + " clip " +
                                 std::to_string(clip);
          EXPECT_EQ(got[0].used, want.used) << at;
          for (int k = 0; k < 6; ++k) {
            EXPECT_NEAR(got[0].s[k], want.s[k], 1e-10 * (std::fabs(want.s[k]) + 1))
                << at << " sum " << k;
            for (std::size_t t = 1; t < targets.size(); ++t)
              EXPECT_EQ(got[t].s[k], got[0].s[k]) << at << " sum " << k << " " << targets[t];
          }
          for (std::size_t t = 1; t < targets.size(); ++t)
            EXPECT_EQ(got[t].used, got[0].used) << at << " " << targets[t];
          ++cases;
        }
  }
  EXPECT_GT(cases, 50);
  RecordProperty("targets", static_cast<int>(targets.size()));
}
