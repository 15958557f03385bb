// SPDX-License-Identifier: Apache-2.0
// The `kalman` method on simulated sequences with a known truth: convergence, drift tracking,
// dead and saturated pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "irnuc/kalman.hpp"
#include "irnuc/metrics.hpp"
#include "irnuc/simulate.hpp"
#include "test_sequences.hpp"

using namespace irnuc;

namespace {

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

Frame<float> to_float(const Frame<std::uint16_t>& f) {
  Frame<float> o(f.width(), f.height());
  for (std::size_t i = 0; i < f.pixels(); ++i) o.data()[i] = f.data()[i];
  return o;
}

double centred_rmse(const Frame<float>& truth, const Frame<float>& test) {
  const double n = static_cast<double>(truth.pixels());
  double mt = 0, mc = 0;
  for (std::size_t i = 0; i < truth.pixels(); ++i) {
    mt += truth.data()[i] / n;
    mc += test.data()[i] / n;
  }
  double s = 0;
  for (std::size_t i = 0; i < truth.pixels(); ++i) {
    const double d = (test.data()[i] - mc) - (truth.data()[i] - mt);
    s += d * d;
  }
  return std::sqrt(s / n);
}

}  // namespace

TEST(KalmanConvergence, BuiltInSceneWithin1000Frames) {
  // The built-in scene with its defaults (128x128, 16 bits) and the method's defaults.
  SimulationParams sp;
  sp.frames = 1000;
  Simulator sim(sp);
  KalmanParams kp0;
  kp0.threads = 1;
  auto k_owner = make_corrector("kalman", sim.width(), sim.height(), kp0);
  Corrector& k = *k_owner;
  Frame<float> truth(128, 128), out(128, 128);
  Frame<std::uint16_t> raw(128, 128);
  double q_end = 0, rough_raw = 0, rough_cor = 0, q_first = 0;
  int n = 0;
  for (int f = 0; sim.next(truth.view(), raw.view()); ++f) {
    k.process(ConstView<std::uint16_t>(raw.view()), out.view());
    if (f == 0) q_first = q_index(truth.view(), out.view());
    if (f >= 950) {
      const Frame<float> rf = to_float(raw);
      q_end += q_index(truth.view(), out.view());
      rough_raw += roughness(rf.view());
      rough_cor += roughness(out.view());
      ++n;
    }
  }
  q_end /= n;
  RecordProperty("q_end", std::to_string(q_end));
  RecordProperty("roughness_ratio", std::to_string(rough_raw / rough_cor));
  EXPECT_GT(q_end, 0.95);
  EXPECT_GT(q_end, q_first);
  EXPECT_GE(rough_raw / rough_cor, 10.0)
      << "raw " << rough_raw / n << " corrected " << rough_cor / n;
}

TEST(KalmanConvergence, TracksGainAndBiasDrift) {
  // Strong Gauss-Markov drift (correlation time 500 frames): the estimates must follow it.
  SimulationParams sp;
  sp.frames = 1500;
  sp.scenario = Scenario::drift;
  Simulator sim(sp);
  KalmanParams kp;
  kp.alpha = kp.beta = 0.999;
  kp.threads = 1;
  auto k_owner = make_corrector("kalman", sim.width(), sim.height(), kp);
  Corrector& k = *k_owner;
  Frame<float> truth(128, 128), out(128, 128);
  Frame<std::uint16_t> raw(128, 128);
  std::vector<double> est_a500, true_a500, est_b500, true_b500;
  double rmse_raw = 0, rmse_cor = 0;
  for (int f = 0; sim.next(truth.view(), raw.view()); ++f) {
    k.process(ConstView<std::uint16_t>(raw.view()), out.view());
    const auto st = k.state();
    if (f == 500 || f == 1499) {
      std::vector<double> ea, ta, eb, tb;
      for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) {
          ea.push_back(st.gain(x, y));
          ta.push_back(sim.gain()(x, y));
          eb.push_back(st.bias(x, y));
          tb.push_back(sim.bias()(x, y));
        }
      if (f == 500) {
        est_a500 = ea, true_a500 = ta, est_b500 = eb, true_b500 = tb;
      } else {
        // The change of the estimates between frames 500 and 1499 follows the true change.
        std::vector<double> dea(ea.size()), dta(ea.size()), deb(ea.size()), dtb(ea.size());
        for (std::size_t i = 0; i < ea.size(); ++i) {
          dea[i] = ea[i] - est_a500[i];
          dta[i] = ta[i] - true_a500[i];
          deb[i] = eb[i] - est_b500[i];
          dtb[i] = tb[i] - true_b500[i];
        }
        // Per-pixel gain and bias trade off against each other (A·T + B), so the output
        // offset A·T̄ + B is what must track: compare it at the scene's mean level.
        std::vector<double> de(ea.size()), dt(ea.size());
        const double tbar = 0.5 * (working_low(16) + working_high(16));
        for (std::size_t i = 0; i < ea.size(); ++i) {
          de[i] = dea[i] * tbar + deb[i];
          dt[i] = dta[i] * tbar + dtb[i];
        }
        const double c = correlation(de, dt);
        RecordProperty("drift_correlation", std::to_string(c));
        EXPECT_GT(c, 0.7);
      }
    }
    if (f >= 1350) {
      // A global offset ramp is indistinguishable from the scene warming up, for this and every
      // scene-based method: compare the fixed pattern, each frame with its mean removed.
      const Frame<float> rf = to_float(raw);
      rmse_raw += centred_rmse(truth, rf);
      rmse_cor += centred_rmse(truth, out);
    }
  }
  RecordProperty("centred_rmse_ratio", std::to_string(rmse_cor / rmse_raw));
  EXPECT_LT(rmse_cor, 0.5 * rmse_raw);
}

TEST(KalmanConvergence, DeadAndSaturatedPixelsStayFiniteAndLocal) {
  SimulationParams sp;
  sp.frames = 600;
  sp.width = 64;
  sp.height = 48;
  Simulator sim(sp);
  // Explicit parameters: the derived ones would see the broken pixels in the first frame.
  KalmanParams kp = test::kalman_model(7, 0.9999, 0.9999, 0.08, 1000, 1e6);
  kp.threads = 1;
  auto clean_owner = make_corrector("kalman", 64, 48, kp);
  auto broken_owner = make_corrector("kalman", 64, 48, kp);
  Corrector &clean = *clean_owner, &broken = *broken_owner;
  Frame<float> truth(64, 48), out_c(64, 48), out_b(64, 48);
  Frame<std::uint16_t> raw(64, 48), bad(64, 48);
  const int dead_x = 20, dead_y = 20, sat_x = 40, sat_y = 30;
  double far_diff = 0, near_err_c = 0, near_err_b = 0;
  for (int f = 0; sim.next(truth.view(), raw.view()); ++f) {
    for (std::size_t i = 0; i < raw.pixels(); ++i) bad.data()[i] = raw.data()[i];
    bad(dead_x, dead_y) = 0;
    bad(sat_x, sat_y) = 65535;
    bad(0, 0) = 0;  // a dead corner pixel too
    clean.process(ConstView<std::uint16_t>(raw.view()), out_c.view());
    broken.process(ConstView<std::uint16_t>(bad.view()), out_b.view());
    for (std::size_t i = 0; i < out_b.pixels(); ++i)
      ASSERT_TRUE(std::isfinite(out_b.data()[i])) << f;
    if (f >= 500) {
      // A neighbour inside the dead pixel's window: its error grows only a little.
      near_err_c += std::fabs(out_c(dead_x + 2, dead_y + 1) - truth(dead_x + 2, dead_y + 1));
      near_err_b += std::fabs(out_b(dead_x + 2, dead_y + 1) - truth(dead_x + 2, dead_y + 1));
      far_diff = std::max(far_diff, static_cast<double>(std::fabs(out_c(55, 5) - out_b(55, 5))));
    }
  }
  EXPECT_EQ(far_diff, 0.0) << "pixels outside the broken pixels' windows are unaffected";
  EXPECT_LT(near_err_b, 1.5 * near_err_c + 100 * 100)
      << "clean " << near_err_c << " broken " << near_err_b;
  const auto st = broken.state();
  EXPECT_TRUE(std::isfinite(st.gain(dead_x, dead_y)));
  EXPECT_TRUE(std::isfinite(st.p_gain(sat_x, sat_y)));
}
