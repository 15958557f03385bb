// SPDX-License-Identifier: Apache-2.0
// kalman-dg: reduces to kalman with its extras off, stops learning on a still scene, ghosts less
// than kalman, stays finite on dead/saturated/NaN pixels and rejects bad parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/kalman_rules.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "irnuc/kalman_dg.hpp"
#include "irnuc/simulate.hpp"

using namespace irnuc;

namespace {

// The settings under which kalman-dg is the paper's filter: no gate, gain reverting to 0, no
// edge term, the clipped window everywhere.
const ParamMap kPlain = {
    {"gate", 0}, {"mean-revert", 0}, {"edge-weight", 0}, {"border-radius", 63}, {"destripe", 0}};

SimulationParams small_sim(Scenario s, long long frames) {
  SimulationParams p;
  p.width = 48;
  p.height = 40;
  p.frames = frames;
  p.scenario = s;
  p.seed = 7;
  return p;
}

}  // namespace

TEST(KalmanDg, ReducesToKalmanWithExtrasOff) {
  Simulator sim(small_sim(Scenario::pan, 300));
  auto k = make_corrector("kalman", 48, 40, {{"threads", 1}, {"mask", 9}});
  ParamMap dp = kPlain;
  dp["mask"] = 9;
  auto d = make_corrector("kalman-dg", 48, 40, dp);
  Frame<float> truth(48, 40), ok(48, 40), od(48, 40);
  Frame<std::uint16_t> raw(48, 40);
  double worst = 0;
  while (sim.next(truth.view(), raw.view())) {
    k->process(raw.view(), ok.view());
    d->process(raw.view(), od.view());
    for (std::size_t i = 0; i < ok.pixels(); ++i)
      worst = std::max(worst, static_cast<double>(std::fabs(ok.data()[i] - od.data()[i])));
  }
  EXPECT_LE(worst, 0.5);
  EXPECT_NEAR(d->effective_params().at("noise-var"), k->effective_params().at("noise-var"),
              1e-6 * k->effective_params().at("noise-var"));
}

TEST(KalmanDg, StillSceneStopsLearning) {
  // A fixed scene with fixed nonuniformity and fresh noise every frame: the camera stares.
  const int w = 40, h = 32;
  std::mt19937 rng(5);
  std::normal_distribution<float> fpn(0.f, 200.f), noise(0.f, 4.f);
  std::vector<float> base(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      base[static_cast<std::size_t>(y) * w + x] =
          20000.f +
          3000.f * std::sin(0.3f * static_cast<float>(x)) * std::cos(0.2f * static_cast<float>(y)) +
          fpn(rng);
  auto dg = make_corrector("kalman-dg", w, h);
  auto plain = make_corrector("kalman-dg", w, h, kPlain);
  Frame<std::uint16_t> f(w, h);
  Frame<float> out(w, h);
  std::vector<float> b2_dg, b2_plain;
  double max_frac = 0, sum_frac = 0;
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = 0; i < base.size(); ++i)
      f.data()[i] = static_cast<std::uint16_t>(std::lround(base[i] + noise(rng)));
    dg->process(f.view(), out.view());
    plain->process(f.view(), out.view());
    if (k >= 2) {
      const double fr = dg->diagnostics().get("updated-fraction");
      max_frac = std::max(max_frac, fr);
      sum_frac += fr;
    }
    if (k == 2) {
      auto s = dg->state().bias, t = plain->state().bias;
      b2_dg.assign(s.data, s.data + s.pixels());
      b2_plain.assign(t.data, t.data + t.pixels());
    }
  }
  EXPECT_LT(max_frac, 0.05);  // noise alone opens a 4-sigma gate on ~0.5% of pixels
  EXPECT_LT(sum_frac / 198.0, 0.02);
  double moved_dg = 0, moved_plain = 0;
  for (std::size_t i = 0; i < b2_dg.size(); ++i) {
    moved_dg += std::fabs(dg->state().bias.data[i] - b2_dg[i]);
    moved_plain += std::fabs(plain->state().bias.data[i] - b2_plain[i]);
  }
  EXPECT_LT(moved_dg, 0.2 * moved_plain) << moved_dg << " vs " << moved_plain;
}

TEST(KalmanDg, GhostsLessThanKalman) {
  SimulationParams p = small_sim(Scenario::ghost, 400);
  p.height = 48;
  p.ghost_stare_start = 100;
  p.ghost_leave = 250;
  p.ghost_resume = 300;
  Simulator sim(p);
  const GhostInfo g = *sim.ghost();
  auto k = make_corrector("kalman", 48, 48, {{"threads", 1}});
  auto d = make_corrector("kalman-dg", 48, 48);
  Frame<float> truth(48, 48), ok(48, 48), od(48, 48);
  Frame<std::uint16_t> raw(48, 48);
  std::vector<double> ek, ed;
  while (sim.next(truth.view(), raw.view())) {
    k->process(raw.view(), ok.view());
    d->process(raw.view(), od.view());
    ek.push_back(region_abs_error(truth.view(), ok.view(), g.mask));
    ed.push_back(region_abs_error(truth.view(), od.view(), g.mask));
  }
  const double gk = ghost_excess(ek, g), gd = ghost_excess(ed, g);
  EXPECT_GT(gk, 0);
  EXPECT_LT(gd, gk / 3) << "kalman " << gk << ", kalman-dg " << gd;
}

namespace {

// Column noise of a frame: std of its column means minus their 9-tap moving average.
double col_noise(const std::vector<double>& img, int w, int h) {
  std::vector<double> c(static_cast<std::size_t>(w), 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) c[x] += img[static_cast<std::size_t>(y) * w + x] / h;
  std::vector<double> r(c.size());
  double mean = 0;
  for (int i = 0; i < w; ++i) {
    const int lo = std::max(0, i - 4), hi = std::min(w - 1, i + 4);
    double s = 0;
    for (int j = lo; j <= hi; ++j) s += c[j];
    r[i] = c[i] - s / (hi - lo + 1);
    mean += r[i] / w;
  }
  double v = 0;
  for (double e : r) v += (e - mean) * (e - mean);
  return std::sqrt(v / (w - 1));
}

// The filter itself held still (B cannot move), so only the destriping stage acts (rows too,
// when it is on: destripe-rows is refused without a stage to configure).
ParamMap stage_only(double rate) {
  ParamMap m = {
      {"gain-sigma", 1e-6}, {"bias-sigma", 1e-3}, {"q-gain", 0}, {"q-bias", 0}, {"destripe", rate}};
  if (rate > 0) m["destripe-rows"] = 1;
  return m;
}

}  // namespace

TEST(KalmanDg, DestripeRemovesColumnAndRowStripesOnAMovingScene) {
  const int w = 64, h = 48;
  std::mt19937 rng(3);
  std::normal_distribution<float> stripe(0.f, 150.f), noise(0.f, 3.f);
  std::vector<float> col(w), row(h);
  for (float& c : col) c = stripe(rng);
  for (float& r : row) r = 0.5f * stripe(rng);
  auto on = make_corrector("kalman-dg", w, h, stage_only(0.02));
  auto off = make_corrector("kalman-dg", w, h, stage_only(0));
  Frame<std::uint16_t> f(w, h);
  Frame<float> oa(w, h), ob(w, h);
  std::vector<double> ea(f.pixels()), eb(f.pixels()), ta(f.pixels()), tb(f.pixels());
  for (int k = 0; k < 600; ++k) {
    // A textured scene panning diagonally by 1.3 px/frame: its columns pass over every sensor
    // column, the fixed stripes do not move.
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double u = x + 1.3 * k, v = y + 0.7 * k;
        const double s = 20000 + 1500 * std::sin(0.37 * u) * std::cos(0.23 * v) +
                         800 * std::sin(0.11 * u + 0.9 * std::sin(0.05 * v));
        ta[static_cast<std::size_t>(y) * w + x] = s;
        f(x, y) = static_cast<std::uint16_t>(std::lround(s + col[x] + row[y] + noise(rng)));
      }
    on->process(f.view(), oa.view());
    off->process(f.view(), ob.view());
  }
  for (std::size_t i = 0; i < f.pixels(); ++i) {
    ea[i] = oa.data()[i] - ta[i];
    eb[i] = ob.data()[i] - ta[i];
  }
  // Transposed errors for the row noise.
  std::vector<double> eat(f.pixels()), ebt(f.pixels());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      eat[static_cast<std::size_t>(x) * h + y] = ea[static_cast<std::size_t>(y) * w + x];
      ebt[static_cast<std::size_t>(x) * h + y] = eb[static_cast<std::size_t>(y) * w + x];
    }
  const double cn_on = col_noise(ea, w, h), cn_off = col_noise(eb, w, h);
  const double rn_on = col_noise(eat, h, w), rn_off = col_noise(ebt, h, w);
  EXPECT_GT(cn_off, 80);
  EXPECT_LT(cn_on, 0.1 * cn_off) << cn_on << " vs " << cn_off;
  EXPECT_LT(rn_on, 0.15 * rn_off) << rn_on << " vs " << rn_off;
}

TEST(KalmanDg, DestripeLeavesAStillSceneAlone) {
  // A still scene full of vertical structure: the gate stays shut, so the stage must not learn
  // the scene's columns as stripes.
  const int w = 48, h = 32;
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 4.f);
  auto on = make_corrector("kalman-dg", w, h);
  auto off = make_corrector("kalman-dg", w, h, {{"destripe", 0}});
  Frame<std::uint16_t> f(w, h);
  Frame<float> oa(w, h), ob(w, h);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        f(x, y) = static_cast<std::uint16_t>(
            std::lround(20000 + 3000 * ((x / 3) % 2) + 500 * std::sin(0.2 * y) + noise(rng)));
    on->process(f.view(), oa.view());
    off->process(f.view(), ob.view());
    for (std::size_t i = 0; i < f.pixels(); ++i)
      worst = std::max(worst, static_cast<double>(std::fabs(oa.data()[i] - ob.data()[i])));
  }
  EXPECT_LT(worst, 5.0) << "the stage moved a still scene by " << worst << " DN";
}

TEST(KalmanDg, DeadSaturatedAndNonFinitePixelsStayFinite) {
  const int w = 24, h = 20;
  std::mt19937 rng(9);
  std::normal_distribution<float> n(0.f, 50.f);
  auto du = make_corrector("kalman-dg", w, h);
  auto df = make_corrector("kalman-dg", w, h);
  Frame<std::uint16_t> f(w, h);
  Frame<float> ff(w, h), out(w, h), outf(w, h);
  for (int k = 0; k < 120; ++k) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        f(x, y) = static_cast<std::uint16_t>(30000 + 2000 * std::sin(0.4 * (x + 0.5 * k)) + n(rng));
    f(3, 4) = 0;                  // dead
    f(10, 10) = 65535;            // saturated
    f(0, 0) = k % 2 ? 0 : 65535;  // flickering, on the corner
    for (std::size_t i = 0; i < f.pixels(); ++i) ff.data()[i] = f.data()[i];
    ff(5, 5) = std::numeric_limits<float>::quiet_NaN();
    ff(6, 5) = std::numeric_limits<float>::infinity();
    du->process(f.view(), out.view());
    df->process(ff.view(), outf.view());
    for (std::size_t i = 0; i < out.pixels(); ++i) {
      ASSERT_TRUE(std::isfinite(out.data()[i])) << "frame " << k << " pixel " << i;
      ASSERT_TRUE(std::isfinite(outf.data()[i])) << "f32 frame " << k << " pixel " << i;
    }
    const Diagnostics dd = du->diagnostics();
    ASSERT_TRUE(std::isfinite(dd.get("mean-p-gain")) && std::isfinite(dd.get("mean-p-bias")) &&
                std::isfinite(dd.get("mean-k-gain")) && std::isfinite(dd.get("mean-k-bias")));
  }
}

TEST(KalmanDg, BadParametersThrow) {
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"mask", 4}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"gate", -1}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"border-radius", 64}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"mean-revert", 0.5}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"alpha", 1.5}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"destripe", -0.1}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"destripe", 1.5}}), InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, {{"threads", 1}}), InvalidArgument);
  KalmanDgParams p;
  p.edge_weight = -1;
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, p), InvalidArgument);
  p = {};
  p.probe_x = 20;
  p.probe_y = 1;
  EXPECT_THROW(make_corrector("kalman-dg", 16, 16, p), InvalidArgument);
  auto c = make_corrector("kalman-dg", 16, 16);
  Frame<std::uint16_t> wrong(8, 8);
  Frame<float> out(16, 16);
  EXPECT_THROW(c->process(wrong.view(), out.view()), InvalidArgument);
}

TEST(KalmanDg, DiagnosticsAndProbe) {
  KalmanDgParams p;
  p.probe_x = 3;
  p.probe_y = 4;
  auto c_owner = make_corrector("kalman-dg", 16, 12, p);
  Corrector& c = *c_owner;
  Frame<std::uint16_t> f(16, 12);
  Frame<float> out(16, 12);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) f(x, y) = static_cast<std::uint16_t>(1000 + 37 * x + 11 * y);
  c.process(f.view(), out.view());
  const Diagnostics d = c.diagnostics();
  EXPECT_GT(d.get("mean-p-gain"), 0);
  EXPECT_GT(d.get("mean-k-bias"), 0);
  EXPECT_EQ(d.get("probe-p-bias"), c.state().p_bias(3, 4));
  EXPECT_DOUBLE_EQ(c.diagnostics().get("updated-fraction"), 1.0);  // frame 0 always updates
  EXPECT_EQ(c.effective_params().count("gate"), 0u);               // derived from frame 1
  c.process(f.view(), out.view());
  EXPECT_GT(c.effective_params().at("gate"), 0);
}

TEST(KalmanRules, TemporalNoiseLeavesOutNonFiniteDifferences) {
  // Differences of Y_1 − Y_0 that overflow to ±Inf (frames at ±3e38) carry no noise estimate:
  // σ_t leaves them out, and with none left it is its floor 0.5, not Inf (kalman-dg's derived
  // gate would be Inf). process() now refuses such frames (beyond ±2^32, InputRange tests), so
  // the rule is checked on the shared helper itself.
  const int w = 8, h = 4;
  std::vector<float> y0(static_cast<std::size_t>(w) * h), y1(y0.size()), d(y0.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      y0[i] = (x % 2 ? -3e38f : 3e38f);
      y1[i] = -y0[i];
    }
  EXPECT_EQ(detail::temporal_sigma(y1.data(), y0.data(), w, h, d.data()), 0.5);
  // One finite row of differences still counts: 2 DN steps give 1.4826·2/2.
  for (int x = 0; x < w; ++x) {
    y0[static_cast<std::size_t>(x)] = 100;
    y1[static_cast<std::size_t>(x)] = 100 + 2.0f * static_cast<float>(x % 2);
  }
  EXPECT_NEAR(detail::temporal_sigma(y1.data(), y0.data(), w, h, d.data()), 1.4826, 1e-6);
}
