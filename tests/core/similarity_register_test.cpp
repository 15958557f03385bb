// SPDX-License-Identifier: Apache-2.0
// The scale-and-translation registration against known warps of an analytic texture, on odd
// shapes: recovered to a hundredth of a pixel at the frame's corners; translation-only agrees
// with register_translation; a flat frame is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/mr_register.hpp"
#include "engine/similarity_register.hpp"

using namespace irnuc::detail;

namespace {

// Smooth texture evaluated exactly at any point: sinusoids of 11-47 px wavelength and blobs.
double texture(double x, double y) {
  const double k = 2 * M_PI;
  return 300 * std::sin(k * (x / 23.0 + y / 41.0) + 0.3) +
         200 * std::sin(k * (x / 37.0 - y / 17.0) + 1.1) + 120 * std::cos(k * (x / 11.0) + 0.7) +
         90 * std::cos(k * (y / 13.0) + 2.0) +
         400 * std::exp(-((x - 40) * (x - 40) + (y - 30) * (y - 30)) / 200.0) -
         350 * std::exp(-((x - 90) * (x - 90) + (y - 70) * (y - 70)) / 300.0);
}

struct Frames {
  std::vector<float> prev, cur;
};

// prev = texture; cur(x, y) = prev at the similarity's map of (x, y).
Frames make(int w, int h, double a, double bx, double by) {
  Frames f{std::vector<float>(static_cast<std::size_t>(w) * h),
           std::vector<float>(static_cast<std::size_t>(w) * h)};
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      f.prev[i] = static_cast<float>(texture(x, y));
      f.cur[i] = static_cast<float>(texture(cx + a * (x - cx) + bx, cy + a * (y - cy) + by));
    }
  return f;
}

// The largest distance, over the frame's four edges, between the fitted and the true map.
double corner_error(const Similarity& s, int w, int h, double a, double bx, double by) {
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  double e = 0;
  for (double x : {0.0, w - 1.0}) e = std::max(e, std::fabs((s.a - a) * (x - cx) + s.bx - bx));
  for (double y : {0.0, h - 1.0}) e = std::max(e, std::fabs((s.a - a) * (y - cy) + s.by - by));
  return e;
}

}  // namespace

TEST(SimilarityRegister, RecoversKnownZoomsAndShiftsOnOddShapes) {
  struct Case {
    int w, h;
    double a, bx, by;
  };
  const Case cases[] = {{160, 120, 1.0, 0.0, 0.0},    {160, 120, 1.012, 0.37, -1.62},
                        {97, 75, 0.988, -0.81, 0.44}, {321, 241, 1.02, 2.3, -1.4},
                        {321, 241, 0.985, -1.7, 2.6}, {200, 83, 1.006, 0.5, 0.5}};
  for (const Case& c : cases) {
    const Frames f = make(c.w, c.h, c.a, c.bx, c.by);
    const int levels = pyramid_levels(c.w, c.h);
    Pyramid pp, pc;
    pp.build(f.prev.data(), c.w, c.h, levels);
    pc.build(f.cur.data(), c.w, c.h, levels);
    const Similarity s = register_similarity(pp, pc, Similarity{}, levels - 1, 0, 4);
    ASSERT_TRUE(s.valid) << c.w << "x" << c.h << " a " << c.a;
    EXPECT_LT(corner_error(s, c.w, c.h, c.a, c.bx, c.by), 0.01)
        << c.w << "x" << c.h << " a " << c.a << " b " << c.bx << "," << c.by << ": got " << s.a
        << " " << s.bx << "," << s.by;
    EXPECT_GT(s.inliers, 0.9);
  }
}

TEST(SimilarityRegister, TranslationOnlyAgreesWithRegisterTranslation) {
  const int w = 173, h = 131;
  for (const double b : {0.0, 0.43, -1.27, 2.8}) {
    const Frames f = make(w, h, 1.0, b, -0.6 * b);
    const int levels = pyramid_levels(w, h);
    Pyramid pp, pc;
    pp.build(f.prev.data(), w, h, levels);
    pc.build(f.cur.data(), w, h, levels);
    const Similarity s = register_similarity(pp, pc, Similarity{}, levels - 1, 0, 4, 8, false);
    ASSERT_TRUE(s.valid) << b;
    EXPECT_EQ(s.a, 1.0);
    EXPECT_NEAR(s.bx, b, 0.01);
    EXPECT_NEAR(s.by, -0.6 * b, 0.01);
    const Shift t = register_translation(pp, pc, 0, 0, 0, 4);
    ASSERT_TRUE(t.valid);
    EXPECT_NEAR(s.bx, t.dx, 0.01) << b;
    EXPECT_NEAR(s.by, t.dy, 0.01) << b;
  }
}

TEST(SimilarityRegister, AFlatFrameOrABadGuessIsInvalid) {
  const int w = 96, h = 80;
  std::vector<float> flat(static_cast<std::size_t>(w) * h, 1234.0f);
  Pyramid pf;
  pf.build(flat.data(), w, h, pyramid_levels(w, h));
  EXPECT_FALSE(register_similarity(pf, pf, Similarity{}, 5, 0, 4).valid);
  const Frames f = make(w, h, 1.0, 0, 0);
  Pyramid pp;
  pp.build(f.prev.data(), w, h, pyramid_levels(w, h));
  Similarity bad;
  bad.a = 0;
  EXPECT_FALSE(register_similarity(pp, pp, bad, 5, 0, 4).valid);
  bad.a = std::nan("");
  EXPECT_FALSE(register_similarity(pp, pp, bad, 5, 0, 4).valid);
}

// The rows are summed in fixed bands: on a pool of any size the fit is the one without a pool,
// bit for bit (a level of 65536 pixels or more runs on the pool).
TEST(SimilarityRegister, APoolGivesTheSameFitBitForBit) {
  const int w = 331, h = 257;
  const Frames f = make(w, h, 1.013, 0.61, -1.27);
  const int levels = pyramid_levels(w, h);
  Pyramid pp, pc;
  pp.build(f.prev.data(), w, h, levels);
  pc.build(f.cur.data(), w, h, levels);
  const Similarity one = register_similarity(pp, pc, Similarity{}, levels - 1, 0, 4, 3);
  ASSERT_TRUE(one.valid);
  EXPECT_LT(corner_error(one, w, h, 1.013, 0.61, -1.27), 0.01);
  for (int threads : {2, 3, 5}) {
    ThreadPool pool(threads);
    const Similarity s =
        register_similarity(pp, pc, Similarity{}, levels - 1, 0, 4, 3, true, &pool);
    EXPECT_EQ(s.a, one.a) << threads;
    EXPECT_EQ(s.bx, one.bx) << threads;
    EXPECT_EQ(s.by, one.by) << threads;
    EXPECT_EQ(s.residual, one.residual) << threads;
    EXPECT_EQ(s.inliers, one.inliers) << threads;
  }
}
