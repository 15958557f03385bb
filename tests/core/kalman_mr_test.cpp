// SPDX-License-Identifier: Apache-2.0
// kalman-mr against known answers: the registered shift is the camera's, a perfect camera
// stays at its noise under every motion, a still scene and frame 0 teach nothing, a pan
// removes the pattern.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/kalman_mr.hpp"
#include "irnuc/simulate.hpp"
#include "test_sequences.hpp"

using namespace irnuc;

namespace {

SimulationParams sim_params(Motion mo, bool null, long long frames = 240) {
  SimulationParams p = test::sim14(320, 240, frames, 0.08, 250, 8);
  p.motion = mo;
  p.no_pattern = null;
  p.seed = 3;
  return p;
}

double rmse(ConstView<float> a, const Frame<float>& b) {
  double s = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) s += (a(x, y) - b(x, y)) * (a(x, y) - b(x, y));
  return std::sqrt(s / static_cast<double>(a.pixels()));
}

struct MrRun {
  std::vector<double> in_rmse, out_rmse, shift_err;
  int learnt = 0;
  double max_out_minus_raw = 0;
};

MrRun run(const SimulationParams& p, KalmanMrParams mp = {}) {
  Simulator sim(p);
  auto c = make_corrector("kalman-mr", p.width, p.height, mp);
  Frame<float> t(p.width, p.height), out(p.width, p.height), rawf(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  MrRun r;
  double px = 0, py = 0;
  while (sim.next(t.view(), raw.view())) {
    c->process(AnyConstView(ConstView<std::uint16_t>(raw.view())), out.view());
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        rawf(x, y) = raw(x, y);
        r.max_out_minus_raw =
            std::max(r.max_out_minus_raw, static_cast<double>(std::fabs(out(x, y) - rawf(x, y))));
      }
    r.in_rmse.push_back(rmse(t.view(), rawf));
    r.out_rmse.push_back(rmse(t.view(), out));
    const Diagnostics d = c->diagnostics();
    if (sim.frame_index() > 1)
      r.shift_err.push_back(std::hypot(d.get("shift-dx") - (sim.camera_x() - px),
                                       d.get("shift-dy") - (sim.camera_y() - py)));
    r.learnt += d.get("learnt") == 1;
    px = sim.camera_x();
    py = sim.camera_y();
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

TEST(KalmanMr, RegisteredShiftIsTheCameraMotion) {
  const MrRun r = run(sim_params(Motion::pan, false));
  std::vector<double> e = r.shift_err;
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  EXPECT_LT(e[e.size() / 2], 0.05) << "median shift error, pixels";
}

TEST(KalmanMr, NullTestStaysAtTheNoiseUnderEveryMotion) {
  for (Motion mo :
       {Motion::pan, Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still}) {
    const MrRun r = run(sim_params(mo, true));
    EXPECT_LE(r.out_rmse[0], r.in_rmse[0] + 1e-3) << motion_name(mo);
    EXPECT_LE(last10(r.out_rmse), 1.5 * last10(r.in_rmse)) << motion_name(mo);
    for (std::size_t k = 0; k < r.out_rmse.size(); ++k)
      ASSERT_LE(r.out_rmse[k], 2.0 * r.in_rmse[k]) << motion_name(mo) << " frame " << k;
  }
}

TEST(KalmanMr, StillSceneAndFrameZeroTeachNothing) {
  SimulationParams p = sim_params(Motion::still, false, 60);
  p.objects = 0;
  const MrRun r = run(p);
  EXPECT_EQ(r.learnt, 0);
  EXPECT_LT(r.max_out_minus_raw, 1e-2);  // output = raw
  const MrRun one = run(sim_params(Motion::pan, false, 1));
  EXPECT_LT(one.max_out_minus_raw, 1e-2);
}

TEST(KalmanMr, PanRemovesMostOfThePattern) {
  const MrRun r = run(sim_params(Motion::pan, false, 400));
  EXPECT_GT(r.learnt, 300);
  EXPECT_LT(last10(r.out_rmse), 0.2 * last10(r.in_rmse));
}
