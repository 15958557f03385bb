// SPDX-License-Identifier: Apache-2.0
// structured against known answers: a perfect camera is left alone under every motion, a still
// camera and frame 0 get no correction, the registration's error and a fine texture's change
// between sub-pixel positions are not learnt, a pan learns the pattern, a column pattern is learnt
// as columns, a saved state continues bit for bit, and the registration follows the camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/simulate.hpp"
#include "irnuc/state.hpp"
#include "test_sequences.hpp"

using namespace irnuc;

namespace {

SimulationParams sim_params(Motion mo, bool null, long long frames) {
  SimulationParams p = test::sim14(160, 120, frames, 0.08, 250, 8);
  p.motion = mo;
  p.no_pattern = null;
  p.seed = 5;
  return p;
}

double rmse(ConstView<float> a, ConstView<float> b) {
  double s = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) s += (a(x, y) - b(x, y)) * (a(x, y) - b(x, y));
  return std::sqrt(s / static_cast<double>(a.pixels()));
}

struct StRun {
  std::vector<double> in_rmse, out_rmse;
  double max_change = 0;  // largest |out − raw| over the run, DN
  int paired = 0;
  double weight_columns = 0;
  double amplitude_columns = 0;           // DN
  double pair_share = 0, want_share = 0;  // the diagnostic, and its sums from the paired flags
};

StRun run(const SimulationParams& p, const ParamMap& mp = {}, ConstView<float> image = {}) {
  Simulator sim(p, image.data ? SceneSource::image : SceneSource::synthetic, image);
  auto c = make_corrector("structured", p.width, p.height, mp);
  Frame<float> t(p.width, p.height), out(p.width, p.height), rawf(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  StRun r;
  double paired_sum = 0, frames_sum = 0;
  while (sim.next(t.view(), raw.view())) {
    c->process(AnyConstView(ConstView<std::uint16_t>(raw.view())), out.view());
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        rawf(x, y) = raw(x, y);
        r.max_change =
            std::max(r.max_change, static_cast<double>(std::fabs(out(x, y) - rawf(x, y))));
      }
    r.in_rmse.push_back(rmse(t.view(), rawf.view()));
    r.out_rmse.push_back(rmse(t.view(), out.view()));
    const Diagnostics d = c->diagnostics();
    r.paired += d.get("paired") == 1;
    r.weight_columns = d.get("weight-columns");
    r.amplitude_columns = d.get("amplitude-columns");
    // The share's definition: frames paired (buffered or key pair) over frames, both decayed
    // by 1 − 1/1024 a frame.
    const double keep = 1.0 - 1.0 / 1024;
    paired_sum = keep * paired_sum + (d.get("paired") == 1 || d.get("key-paired") == 1);
    frames_sum = keep * frames_sum + 1;
    r.pair_share = d.get("pair-share");
    r.want_share = paired_sum / frames_sum;
  }
  return r;
}

double last10(const std::vector<double>& v) {
  const std::size_t k = std::max<std::size_t>(1, v.size() / 10);
  double s = 0;
  for (std::size_t i = v.size() - k; i < v.size(); ++i) s += v[i];
  return s / static_cast<double>(k);
}

}  // namespace

TEST(Structured, NullTestStaysAtTheNoiseUnderEveryMotion) {
  for (Motion mo :
       {Motion::pan, Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still}) {
    const StRun r = run(sim_params(mo, true, 240));
    EXPECT_LE(r.out_rmse[0], r.in_rmse[0] + 1e-3) << motion_name(mo);
    EXPECT_LE(last10(r.out_rmse), 1.25 * last10(r.in_rmse)) << motion_name(mo);
    for (std::size_t k = 0; k < r.out_rmse.size(); ++k)
      ASSERT_LE(r.out_rmse[k], 1.5 * r.in_rmse[k]) << motion_name(mo) << " frame " << k;
  }
}

TEST(Structured, WhatTheRegistrationMissesIsNotLearntAsLines) {
  // A perfect camera panning the smooth synthetic scene with 4 DN of noise: a pair's residual
  // holds the scene's slope times the registration's error, over whole edges and alike for both
  // estimates, which took it for rows and shading (1.9x the noise over the last 10 %).
  // residual-shift fits that shift to each residual and takes it out.
  SimulationParams p = test::sim14(160, 120, 400, 0.08, 250, 4);
  p.motion = Motion::pan;
  p.no_pattern = true;
  p.seed = 2;
  const StRun r = run(p);
  EXPECT_LE(last10(r.out_rmse), 1.5 * last10(r.in_rmse));
  EXPECT_LE(r.out_rmse[0], r.in_rmse[0] + 1e-3);
}

TEST(Structured, AHoveringCameraDoesNotLearnAFineTextureAsGrain) {
  // A fine texture (each pixel its own value, then a 3x3 mean) changes between sub-pixel
  // positions beyond any shift: a hovering camera pairs the same texture again and again,
  // and what repeats of that change was learnt as grain (at 2 DN of noise). grain-residual
  // weighs the grain's amplitude against the pairs' unexplained residual.
  Frame<float> tex(240, 180), img(240, 180);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = 0; y < tex.height(); ++y)
    for (int x = 0; x < tex.width(); ++x) tex(x, y) = u(rng);
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      float s = 0;
      for (int j = -1; j <= 1; ++j)
        for (int i = -1; i <= 1; ++i)
          s += tex(std::clamp(x + i, 0, img.width() - 1), std::clamp(y + j, 0, img.height() - 1));
      img(x, y) = s / 9 + 0.002f * static_cast<float>(x + y);
    }
  SimulationParams p = test::sim14(160, 120, 400, 0.08, 250, 2);
  p.motion = Motion::jitter;
  p.no_pattern = true;
  p.seed = 7;
  // Measured: 1.06x the noise over the last 10 %; with grain-residual 0, 1.76x.
  const StRun r = run(p, {}, img.view());
  EXPECT_LE(last10(r.out_rmse), 1.5 * last10(r.in_rmse));
  EXPECT_LE(r.out_rmse[0], r.in_rmse[0] + 1e-3);
}

TEST(Structured, StillCameraAndFrameZeroGetNoCorrection) {
  SimulationParams p = sim_params(Motion::still, false, 80);
  p.objects = 0;
  const StRun r = run(p);
  EXPECT_EQ(r.paired, 0);
  EXPECT_EQ(r.max_change, 0.0);  // output = raw exactly
  const StRun one = run(sim_params(Motion::pan, false, 1));
  EXPECT_EQ(one.max_change, 0.0);
}

TEST(Structured, AStillCameraWhoseRegistrationFollowsItsObjectsLearnsNothing) {
  // A perfect still camera, 4 DN of noise, over the synthetic scene's smooth background: its
  // objects all move left, and the registration follows them (the camera "moves" ~47 px). Its
  // pairs then taught the background's slope as 125 DN of columns: 11x the noise over the last
  // 10 % without min-change. The frames differ only where the objects are.
  SimulationParams p = test::sim14(160, 120, 400, 0.08, 250, 4);
  p.motion = Motion::still;
  p.no_pattern = true;
  p.seed = 5;
  const StRun off = run(p, {{"min-change", 0}});
  ASSERT_GT(last10(off.out_rmse), 3 * last10(off.in_rmse)) << "the sequence no longer fools it";
  const StRun r = run(p);
  EXPECT_LE(last10(r.out_rmse), 1.1 * last10(r.in_rmse));
  EXPECT_EQ(r.max_change, 0.0);
}

TEST(Structured, PanRemovesMostOfThePattern) {
  const StRun r = run(sim_params(Motion::pan, false, 300));
  EXPECT_GT(r.paired, 50);
  EXPECT_LT(last10(r.out_rmse), 0.25 * last10(r.in_rmse));
}

TEST(Structured, ColumnPatternIsLearntAsColumns) {
  // Only column stripes (no grain, no gain pattern): the column part carries the correction.
  SimulationParams p = sim_params(Motion::pan, false, 240);
  p.gain_sigma = 0;
  p.bias_sigma = 0;
  p.col_stripe_sigma = 200;
  const StRun cols = run(p, {{"grain", 0}, {"rows", 0}, {"gain", 0}});
  // The weight: the split-half reliability (near 1 here) times the path's cover of the lines,
  // span/(span + 6 px) over this pan's 30-odd pixels across the columns (0.85).
  EXPECT_GT(cols.weight_columns, 0.8);
  // The measured amplitude is the columns' own: σ 200 DN drawn over 160 columns.
  EXPECT_NEAR(cols.amplitude_columns, 200, 40);
  EXPECT_LT(last10(cols.out_rmse), 0.25 * last10(cols.in_rmse));
  // With the column part switched off too, nothing else may take it for scene. (The gain part
  // alone would take column offsets for gain: it learns after the offsets, not instead of them;
  // the shading would hold their wide waves.)
  const StRun none =
      run(p, {{"grain", 0}, {"rows", 0}, {"columns", 0}, {"gain", 0}, {"shading", 0}});
  EXPECT_EQ(none.max_change, 0.0);
}

TEST(Structured, LineProfilesLearnColumnsWithoutAPairAndLeaveACleanStillCameraAlone) {
  // Pairs never apply (min-pairs beyond the run): what is removed comes from the line profiles.
  SimulationParams p = sim_params(Motion::pan, false, 240);
  p.gain_sigma = 0;
  p.bias_sigma = 0;
  p.col_stripe_sigma = 200;
  const ParamMap no_pairs{{"grain", 0}, {"rows", 0}, {"min-pairs", 100000}};
  const StRun prof = run(p, no_pairs);
  EXPECT_EQ(prof.weight_columns, 0.0);
  EXPECT_LT(last10(prof.out_rmse), 0.5 * last10(prof.in_rmse));
  ParamMap off = no_pairs;
  off["profile-columns"] = 0;
  EXPECT_EQ(run(p, off).max_change, 0.0);
  // A still camera never gives a pair, but its column stripes stand out of the scene along
  // the columns as much as a moving one's: learnt the same.
  SimulationParams still = p;
  still.motion = Motion::still;
  still.objects = 0;
  const StRun striped = run(still, no_pairs);
  EXPECT_LT(last10(striped.out_rmse), 0.5 * last10(striped.in_rmse));
  // The same still camera without a pattern: its scene's columns are no evidence, nothing is
  // applied from frame 0 on (with the pairs allowed too: they have nothing to learn from).
  still.no_pattern = true;
  EXPECT_EQ(run(still, no_pairs).max_change, 0.0);
  EXPECT_EQ(run(still).max_change, 0.0);
}

TEST(Structured, PolesSpanningAStillFrameAreLeftAlone) {
  // Two 6-px poles and a 2-px wire spanning a still camera's frame over a smooth scene, with
  // 8 DN of noise: each of their columns holds the same edge in every row and every frame, the
  // scene no single view can tell from column offsets. They (and the 15-column high-pass's halo
  // around them) are a third of the columns, far out of the others: no evidence (and no
  // offset), nothing is applied. (Poles or bars over most columns pass: docs/methods.md.)
  const int w = 160, h = 120;
  auto c = make_corrector("structured", w, h, ParamMap{});
  Frame<float> in(w, h), out(w, h);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 8.0f);
  double most = 0, evidence = 0;
  for (int k = 0; k < 80; ++k) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool pole = x % 80 >= 20 && x % 80 < 26, wire = x == 60 || x == 61;
        in(x, y) = 2000.0f + 6.0f * x + 4.0f * y + (pole ? 1500.0f : 0.0f) +
                   (wire ? 400.0f : 0.0f) + noise(rng);
      }
    c->process(AnyConstView(in.view()), out.view());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        most = std::max(most, static_cast<double>(std::fabs(out(x, y) - in(x, y))));
    evidence = std::max(evidence, c->diagnostics().get("profile-columns-evidence"));
  }
  EXPECT_EQ(most, 0.0);
  EXPECT_LT(evidence, 5.0);
}

TEST(Structured, RarePairsTeachNothing) {
  // The pair-learnt parts are weighted by the share of frames that learnt from a pair: a pan
  // pairs most frames (its share is the decayed count of its paired flags), and with the gate
  // put out of reach (min-pair-share 1: full weight only at a share of 1.5) nothing pair-learnt
  // is applied; with the line profiles off too, the output is the input.
  SimulationParams p = sim_params(Motion::pan, false, 160);
  const StRun pan = run(p);
  EXPECT_NEAR(pan.pair_share, pan.want_share, 1e-6);
  EXPECT_GT(pan.pair_share, 0.2);  // 0.38: pairs start once the camera moved min-shift
  EXPECT_LT(last10(pan.out_rmse), 0.5 * last10(pan.in_rmse));
  const StRun gated = run(p, {{"min-pair-share", 1}, {"profile-columns", 0}, {"profile-rows", 0}});
  EXPECT_GT(gated.paired, 20);  // 42: without corrections the pattern holds more back
  EXPECT_EQ(gated.weight_columns, 0.0);
  EXPECT_EQ(gated.max_change, 0.0);
}

// Runs p, saves the state after frame `at`, restores it into a second corrector and checks
// that both give the same output bit for bit from then on. Returns the frames whose
// diagnostic `count` was 1 (empty: none counted).
int resumes_bit_for_bit(const SimulationParams& p, const ParamMap& mp, long long at,
                        const char* count = "") {
  Simulator sim(p);
  auto a = make_corrector("structured", p.width, p.height, mp);
  Frame<float> t(p.width, p.height), oa(p.width, p.height), ob(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  std::unique_ptr<Corrector> b;
  long long k = 0;
  int counted = 0;
  while (sim.next(t.view(), raw.view())) {
    const AnyConstView in(ConstView<std::uint16_t>(raw.view()));
    a->process(in, oa.view());
    if (*count) counted += a->diagnostics().get(count) == 1;
    if (k == at) b = restore_corrector(a->save_state());
    if (b && k > at) {
      b->process(in, ob.view());
      for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
          EXPECT_EQ(oa(x, y), ob(x, y)) << "frame " << k;
          if (oa(x, y) != ob(x, y)) return counted;
        }
    }
    ++k;
  }
  EXPECT_TRUE(b);
  return counted;
}

TEST(Structured, SavedStateContinuesBitForBit) {
  resumes_bit_for_bit(sim_params(Motion::pan, false, 160), {}, 100);
  // The full-resolution registration images (level 0 read) continue as well.
  resumes_bit_for_bit(sim_params(Motion::pan, false, 160), {{"pair-level", 0}}, 100);
}

// A camera that stops keeps learning, from the frames it buffered while it moved: the buffered
// frame nearest a whole-pixel displacement is chosen by the chained positions, which err by
// tenths of a pixel, and a still camera would choose the same one, and fail the same test, at
// every frame of its stop. A registration that passes its tests but not the whole-pixel one
// puts that frame where it measured it, so the next frame chooses another (without: no pair in
// the 240 still frames, 109 DN over the last 10 %; with: 120 and 51 DN).
TEST(Structured, AStoppedCameraGoesOnLearningFromTheFramesItBuffered) {
  SimulationParams p = sim_params(Motion::stopgo, false, 400);
  p.width = 320;
  p.height = 240;
  Simulator sim(p);
  auto c = make_corrector("structured", p.width, p.height, {});
  Frame<float> t(p.width, p.height), out(p.width, p.height), rawf(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  int still = 0, still_paired = 0;
  double last_x = 0, in = 0, err = 0;
  for (long long k = 0; sim.next(t.view(), raw.view()); ++k) {
    c->process(AnyConstView(ConstView<std::uint16_t>(raw.view())), out.view());
    const bool stopped = k > 0 && sim.camera_x() == last_x;
    last_x = sim.camera_x();
    still += stopped;
    still_paired += stopped && c->diagnostics().get("paired") == 1;
    if (k >= 360) {
      for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) rawf(x, y) = raw(x, y);
      in += rmse(t.view(), rawf.view()) / 40;
      err += rmse(t.view(), out.view()) / 40;
    }
  }
  EXPECT_GT(still, 200);  // two stops of 120 frames, the first from frame 0
  EXPECT_GT(still_paired, 60);
  EXPECT_LT(err, 0.15 * in) << "raw " << in;
}

TEST(Structured, BadPixelsKeepTheirGrain) {
  // A pan that learns; from frame 150 one pixel is NaN on every frame: both estimates of its
  // grain stay as they were while the pixels around it keep learning, and the output stays
  // finite (the bad pixel filled from its neighbours).
  const SimulationParams p = sim_params(Motion::pan, false, 260);
  Simulator sim(p);
  auto c = make_corrector("structured", p.width, p.height, ParamMap{});
  Frame<float> t(p.width, p.height), in(p.width, p.height), out(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  const std::size_t bad = 60 * static_cast<std::size_t>(p.width) + 80, near = bad + 3;
  auto grain = [&](std::size_t i) {
    const SavedState s = c->save_state();
    return std::vector<float>{s.find("grain-a")->f32[i], s.find("grain-b")->f32[i]};
  };
  std::vector<float> bad_before, near_before;
  long long k = 0;
  while (sim.next(t.view(), raw.view())) {
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) in(x, y) = raw(x, y);
    if (k >= 150) in.data()[bad] = std::numeric_limits<float>::quiet_NaN();
    if (k == 150) {
      bad_before = grain(bad);
      near_before = grain(near);
    }
    c->process(in.view(), out.view());
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) ASSERT_TRUE(std::isfinite(out(x, y))) << "frame " << k;
    ++k;
  }
  EXPECT_EQ(grain(bad), bad_before);
  EXPECT_NE(grain(near), near_before) << "the neighbour learnt nothing: the test proves nothing";
}

TEST(Structured, OutputIsTheSameForAnyNumberOfThreads) {
  // The per-pixel passes run over row bands fixed by the height and their sums combine in band
  // order: 1, 2 and 3 threads give the same output bit for bit, while the pan learns.
  const SimulationParams p = sim_params(Motion::pan, false, 140);
  Simulator sim(p);
  std::vector<std::unique_ptr<Corrector>> cs;
  for (int threads : {1, 2, 3})
    cs.push_back(make_corrector("structured", p.width, p.height, {{"threads", threads}}));
  Frame<float> t(p.width, p.height);
  std::vector<Frame<float>> out;
  for (int i = 0; i < 3; ++i) out.emplace_back(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  long long k = 0, paired = 0;
  while (sim.next(t.view(), raw.view())) {
    const AnyConstView in(ConstView<std::uint16_t>(raw.view()));
    for (std::size_t i = 0; i < cs.size(); ++i) cs[i]->process(in, out[i].view());
    paired += cs[0]->diagnostics().get("paired") == 1;
    for (std::size_t i = 1; i < cs.size(); ++i)
      for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x)
          ASSERT_EQ(out[0](x, y), out[i](x, y)) << "frame " << k << ", " << i + 1 << " threads";
    ++k;
  }
  EXPECT_GT(paired, 20) << "nothing was learnt: the test proves nothing";
}

TEST(Structured, LearningBehindAppliesWhatTheFrameBeforeTaught) {
  // learn-behind learns from a frame after writing its output: frame k's output is the input
  // less the correction the synchronous run held after frame k − 1, its diagnostics are that
  // run's of frame k − 1, and the state ends the same bit for bit, with a bad pixel whose
  // learnt values the bad-pixel stage puts back after the learning (gain off: out = y − bias).
  const SimulationParams p = sim_params(Motion::pan, false, 160);
  Simulator sim(p);
  const ParamMap mp{{"gain", 0}};
  ParamMap mb = mp;
  mb["learn-behind"] = 1;
  auto a = make_corrector("structured", p.width, p.height, mp);
  auto b = make_corrector("structured", p.width, p.height, mb);
  Frame<std::uint8_t> map(p.width, p.height);
  std::fill(map.data(), map.data() + map.pixels(), std::uint8_t{0});
  map(70, 50) = 1;
  a->set_bad_pixels(map.view());
  b->set_bad_pixels(map.view());
  Frame<float> t(p.width, p.height), oa(p.width, p.height), ob(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  std::vector<float> bias_before;
  Diagnostics diag_before;
  long long k = 0, paired = 0;
  while (sim.next(t.view(), raw.view())) {
    const AnyConstView in(ConstView<std::uint16_t>(raw.view()));
    a->process(in, oa.view());
    b->process(in, ob.view());
    float lo = raw(0, 0), hi = lo;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        lo = std::min(lo, static_cast<float>(raw(x, y)));
        hi = std::max(hi, static_cast<float>(raw(x, y)));
      }
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        if (map(x, y)) continue;  // the bad pixel's output is its neighbours'
        const float c = k ? bias_before[static_cast<std::size_t>(y) * p.width + x] : 0.0f;
        const float want = std::clamp(static_cast<float>(raw(x, y)) - c, 2 * lo - hi, 2 * hi - lo);
        ASSERT_EQ(ob(x, y), want) << "frame " << k << " at " << x << "," << y;
      }
    if (k > 0)
      for (const auto& v : diag_before) {
        const double got = b->diagnostics().get(v.name);
        if (std::isnan(v.value))
          ASSERT_TRUE(std::isnan(got)) << v.name << ", frame " << k;
        else
          ASSERT_EQ(got, v.value) << v.name << ", frame " << k;
      }
    const CorrectorState s = a->state();
    bias_before.resize(static_cast<std::size_t>(p.width) * p.height);
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x)
        bias_before[static_cast<std::size_t>(y) * p.width + x] = s.bias(x, y);
    diag_before = a->diagnostics();
    paired += diag_before.get("paired") == 1;
    ++k;
  }
  EXPECT_GT(paired, 20) << "nothing was learnt: the test proves nothing";
  const SavedState sa = a->save_state(), sb = b->save_state();
  ASSERT_EQ(sa.planes.size(), sb.planes.size());
  for (std::size_t i = 0; i < sa.planes.size(); ++i) {
    EXPECT_EQ(sa.planes[i].f32, sb.planes[i].f32) << sa.planes[i].name;
    EXPECT_EQ(sa.planes[i].f64, sb.planes[i].f64) << sa.planes[i].name;
  }
}

TEST(Structured, GainIsLearntAndTheNullTestHolds) {
  // A gain-only pattern (no offsets): the offsets alone leave the gain's scene-shaped residue
  // (what they learn is each pixel's offset at the scene levels it saw), the gain part removes
  // more of it; on a perfect camera it still corrects nothing beyond the noise.
  SimulationParams p = sim_params(Motion::pan, false, 300);
  p.bias_sigma = 0;
  const StRun off = run(p, {{"gain", 0}}), on = run(p);
  EXPECT_LT(last10(on.out_rmse), 0.97 * last10(off.out_rmse));
  const StRun null = run(sim_params(Motion::pan, true, 300));
  for (std::size_t k = 0; k < null.out_rmse.size(); ++k)
    ASSERT_LE(null.out_rmse[k], 1.5 * null.in_rmse[k]) << "frame " << k;
}

// RMS errors (px, x and y pooled) against the simulator's camera path of the learnt pairs'
// shifts over the second half and of the registered position since frame 0 over every tracked
// frame, on a pan (null: no pattern to pull the registration) with the given params; 320x240,
// so that the registration's coarsest level is 2 and pair-level 1 is finer.
struct RegistrationError {
  double pairs = 0, position = 0;
};
RegistrationError registration_error(bool null, const ParamMap& mp) {
  SimulationParams p = sim_params(Motion::pan, null, 240);
  p.width = 320;
  p.height = 240;
  Simulator sim(p);
  auto c = make_corrector("structured", p.width, p.height, mp);
  Frame<float> t(p.width, p.height), out(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  std::vector<double> cx, cy;
  double s = 0, sp = 0;
  int n = 0, np = 0;
  while (sim.next(t.view(), raw.view())) {
    c->process(AnyConstView(ConstView<std::uint16_t>(raw.view())), out.view());
    cx.push_back(sim.camera_x());
    cy.push_back(sim.camera_y());
    const Diagnostics d = c->diagnostics();
    const std::size_t i = cx.size() - 1;
    const double px = d.get("position-x") - (cx[i] - cx[0]);
    const double py = d.get("position-y") - (cy[i] - cy[0]);
    if (std::isfinite(px) && std::isfinite(py)) {
      sp += px * px + py * py;
      np += 2;
    }
    const auto lag = static_cast<std::size_t>(d.get("pair-lag"));
    if (d.get("paired") != 1 || lag == 0 || i < 120) continue;
    const double ex = d.get("pair-dx") - (cx[i] - cx[i - lag]);
    const double ey = d.get("pair-dy") - (cy[i] - cy[i - lag]);
    s += ex * ex + ey * ey;
    n += 2;
  }
  EXPECT_GT(n, 100) << "too few pairs to measure";
  EXPECT_GT(np, static_cast<int>(cx.size())) << "most frames are tracked";
  return {std::sqrt(s / std::max(n, 1)), std::sqrt(sp / std::max(np, 1))};
}

// pair-level refines a learnt pair's shift at half resolution: less of the coarse level's bias.
TEST(Structured, PairLevelRefinesThePairShifts) {
  const double coarse = registration_error(true, {{"pair-level", -1}}).pairs;
  const double fine = registration_error(true, {}).pairs;
  EXPECT_LT(fine, 0.06);
  EXPECT_LT(fine, 0.6 * coarse) << "coarse " << coarse;
}

// The registration's band-pass (register-blur, register-highpass) keeps the pattern left in
// the corrected frames from pulling the registration (on this synthetic scene: pairs 0.019 ->
// 0.012 px RMS, position 0.25 -> 0.22 px; on the suite's infrared100 pans far more, see
// bench/registration_eval.py).
TEST(Structured, RegistrationFilterKeepsThePatternFromPullingTheShifts) {
  // Without the gain part, which changes what the corrected frames keep (with it: pairs
  // 0.018 -> 0.015 px), and with the pairs of at least 2.5 px and 0.35 px remainder this was
  // measured with: the default 1-px pairs of this smooth synthetic scene gain less from the
  // band-pass (pairs 0.023 -> 0.020 px, the position 0.19 -> 0.23 px), while on the suite's
  // infrared100 sequences it takes stop-and-go from 543 to 111 DN and jitter from 485 to 97.
  // The parts of after the band-pass off too (the line and shading solves, the key pairs, the
  // slope weights, the new-view and cover rules): with them the position does not gain here
  // (0.2257 px unfiltered, 0.2267 filtered), the pattern they leave pulling less.
  const ParamMap base{{"gain", 0},        {"min-shift", 2.5}, {"max-fraction", 0.35},
                      {"line-solve", 0},  {"shading", 0},     {"key-shift", 0},
                      {"shift-sigma", 0}, {"new-view", 0},    {"cover", 0}};
  ParamMap unfiltered = base;
  unfiltered["register-blur"] = 0;
  unfiltered["register-highpass"] = 0;
  const RegistrationError plain = registration_error(false, unfiltered);
  const RegistrationError filtered = registration_error(false, base);
  EXPECT_LT(filtered.pairs, 0.8 * plain.pairs)
      << "plain " << plain.pairs << ", filtered " << filtered.pairs;
  EXPECT_LT(filtered.position, plain.position)
      << "plain " << plain.position << ", filtered " << filtered.position;
}

// Wide pattern only (shading over 32-px cells and 20-px bands, no grain or gain): the line and
// shading solves learn it in a few pairs, where the splitting update of the lines and the grain
// took hundreds (measured: 199 DN in, 32.6 out; 62.0 without the shading, 151.5 without either).
TEST(Structured, ShadingAndBandsAreSolvedNotDiffused) {
  SimulationParams p = sim_params(Motion::pan, false, 240);
  p.gain_sigma = 0;
  p.bias_sigma = 0;
  p.shading_sigma = 150;
  p.shading_cell = 32;
  p.bands_sigma = 60;
  p.bands_width = 20;
  const StRun both = run(p);
  const StRun lines = run(p, {{"shading", 0}});
  const StRun neither = run(p, {{"shading", 0}, {"line-solve", 0}});
  EXPECT_LT(last10(both.out_rmse), 0.25 * last10(both.in_rmse));
  EXPECT_LT(last10(both.out_rmse), 0.7 * last10(lines.out_rmse));
  EXPECT_LT(last10(lines.out_rmse), 0.6 * last10(neither.out_rmse));
}

// zoom: on a zoom (magnification changing about the centre) the zoom pairs take out most of
// the pixel pattern, which the translation pairs cannot touch; a perfect camera under every
// motion stays at its noise, and a pan's output is what it is without zoom.
// At 160x120 the synthetic scene's temporal differences are too faint to register a zoom
// (the zoom evidence stays above 0.75): the zoom runs are 320x240.
SimulationParams zoom_params(long long frames) {
  SimulationParams p = test::sim14(320, 240, frames, 0.08, 250, 8);
  p.motion = Motion::zoom;
  p.seed = 5;
  return p;
}

TEST(Structured, ZoomPairsLearnTheGrainOfAZoomAndNothingElse) {
  const ParamMap zoom{{"zoom", 1}}, no_zoom{{"zoom", 0}};
  const StRun off = run(zoom_params(200), no_zoom);
  const StRun on = run(zoom_params(200), zoom);
  EXPECT_GT(last10(off.out_rmse), 0.95 * last10(off.in_rmse));  // translation pairs: none
  EXPECT_LT(last10(on.out_rmse), 0.8 * last10(on.in_rmse));
  for (Motion mo :
       {Motion::pan, Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still}) {
    const StRun r = run(sim_params(mo, true, 240), zoom);
    EXPECT_LE(r.out_rmse[0], r.in_rmse[0] + 1e-3) << motion_name(mo);
    EXPECT_LE(last10(r.out_rmse), 1.25 * last10(r.in_rmse)) << motion_name(mo);
  }
  const StRun pan_off = run(sim_params(Motion::pan, false, 160), no_zoom);
  const StRun pan_on = run(sim_params(Motion::pan, false, 160), zoom);
  EXPECT_EQ(pan_off.out_rmse, pan_on.out_rmse);
}

TEST(Structured, ZoomStateContinuesBitForBit) {
  EXPECT_GT(resumes_bit_for_bit(zoom_params(100), {{"zoom", 1}}, 50, "zoom-paired"), 40);
}
