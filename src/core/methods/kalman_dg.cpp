// SPDX-License-Identifier: Apache-2.0
// The `kalman-dg` method: the paper's filter plus a temporal gate against ghosting, a gain that
// reverts to 1, edge-aware R, a border-symmetric local mean (the staged kernel, SIMD and
// threaded) and a motion-gated column/row destriping stage on the output.
#include "irnuc/kalman_dg.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/kalman_params_common.hpp"
#include "engine/kalman_rules.hpp"
#include "engine/kalman_staged.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

const ParamTable<KalmanDgParams>& KalmanDgParams::table() {
  using P = KalmanDgParams;
  static const ParamTable<P> t = detail::staged_kalman_table<P>([](ParamTable<P>& tab) {
    const auto gated = [](const P& p) { return !p.gate || *p.gate > 0; };
    tab.add(
        "gate", &P::gate, 0.0, 1e7,
        "temporal gate g (DN of pixel noise): a pixel updates only when its watched value "
        "moved since its last update by more than g (Y) or g/sqrt(window pixels) (T), so "
        "a still scene stops teaching the filter (no ghost); 0 disables",
        "4 * sigma_t, sigma_t = max(0.5, 1.4826 * MAD(horizontal differences of Y_1 - Y_0) / 2)");
    tab.flag("gate-source", &P::gate_on_mean,
             "what the gate watches: 1 the local mean T (scene motion; per-pixel noise and "
             "drift average out), 0 the pixel Y itself")
        .used_if(gated, "when gate = 0");
    tab.flag("gate-predict", &P::gate_predict,
             "1: gated pixels still run the prediction (state reverts, P grows by Q); 0: they "
             "are frozen")
        .used_if(gated, "when gate = 0");
    tab.flag("mean-revert", &P::mean_revert,
             "1: the Gauss-Markov gain reverts to 1 (A <- 1 + alpha (A - 1)); 0: to 0 as in "
             "the paper");
    tab.add("edge-weight", &P::edge_weight, 0.0, 1e3,
            "c in R_eff = R + c * max(0, var_w(Y) - s^2): less trust in the local mean where "
            "the window holds scene structure; 0 disables");
  });
  return t;
}

namespace detail {
namespace {

struct KalmanDg : StagedMethodBase {
  static constexpr MethodMeta meta{
      "kalman-dg",
      "the paper's Kalman filter with de-ghosting: temporal update gate, gain reverting to 1, "
      "edge-aware noise, border-symmetric local mean",
      "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-dg",
      "the edge-term reference s^2 (1.4826 MAD of Y - T over the whole first frame) and the "
      "destriping stage (column means over the whole frame)",
      /*warm_start=*/true,
      /*needs_calibration=*/false,
      kGatedKalmanDiagnostics};
  using Params = KalmanDgParams;
  // As kalman-robust's staged filter without t0 (no threads parameter: every hardware thread).
  static WorkingBytes working_bytes(int w, int h, const Params& p) {
    return {plane_bytes(w, h, 9 * sizeof(float)) + 64u * (static_cast<std::uint64_t>(w) + h) +
                row_buffer_bytes(w, h, worker_threads(0), p.mask / 2 + p.border_radius),
            plane_bytes(w, h, 7 * sizeof(float))};
  }

  void init(const MethodSetup<Params>& s) {
    // No `threads` parameter: the bands run on every hardware thread.
    allocate(s.width, s.height, s.params.mask / 2, s.params.border_radius, s.params.edge_weight > 0,
             0, false);
  }

  void step(MethodStep<Params>& s) {
    Params& p = s.params;
    auto& st = state;
    const int w = s.width;
    if (!st.initialised) st.level.choose(s.in);
    s.in = st.level.apply(s.in);
    if (!st.initialised) {
      // The kalman auto rules, on the paper's clipped window.
      const Frame0Scale f0 = frame0(s.in, p.mask / 2);
      st.start(p, f0.s, f0.mean_t, win, s.warm);
      if (s.warm) st.level.shift_bias(st.a.data(), st.b.data(), st.a.pixels());
      st.consts.s2 = static_cast<float>(f0.s * f0.s);
    } else if (s.frame == 1 && !p.gate) {
      p.gate = 4.0 * sigma_t(s.in);  // noise alone opens a 4σ gate on 0.5% of pixel-frames
    }
    st.set_gate(p.gate, s.frame);

    // Probe gains need the pre-update state: computed before the kernel runs, directly from the
    // probe's window (O(mask²)).
    ProbeGain probe_k{0, 0};
    const int px = p.probe_x, py = p.probe_y;
    if (px >= 0) {
      const int xa = win.xlo[px], xb = win.xhi[px], ya = win.ylo[py], yb = win.yhi[py];
      const WindowSums ws = window_sums(s.in, xa, xb, ya, yb);
      const float t = static_cast<float>(ws.sum / ws.count);
      const std::size_t i = static_cast<std::size_t>(py) * w + px;
      float yv = 0;
      switch (s.in.type) {
        case PixelType::u8: yv = s.in.as<std::uint8_t>()(px, py); break;
        case PixelType::u16: yv = s.in.as<std::uint16_t>()(px, py); break;
        case PixelType::f32: yv = s.in.as<float>()(px, py); break;
      }
      const auto& c = st.consts;
      const float thr = c.gate_on_mean ? c.gate * win.inv_sqrt_w[px] * win.inv_sqrt_h[py] : c.gate;
      const float watched = c.gate_on_mean ? t : yv,
                  ref = c.gate_on_mean ? st.tref.data()[i] : st.yref.data()[i];
      if (c.gate <= 0 || std::fabs(watched - ref) > thr) {
        double r = c.r;
        if (c.edge > 0) {
          const double mt = ws.sum / ws.count,
                       excess = ws.sq / ws.count - mt * mt - static_cast<double>(c.s2);
          if (excess > 0) r = static_cast<float>(c.r + c.edge * excess);
        }
        probe_k =
            probe_gain(st.paa.data()[i], st.pab.data()[i], st.pbb.data()[i], t, r, c.alpha, c.beta);
      }
    }

    run_frame(s, st.consts, probe_k);
    // The stage learns from frames where the gate let pixels through, i.e. the scene moved:
    // scene columns then pass over different sensor columns and average out of S, while the
    // fixed column pattern does not. Frame 0 (always "updated") teaches nothing.
    if (p.destripe > 0)
      st.destriper->apply(s.out, st.updated_fraction, s.frame > 0, p.destripe, p.destripe_rows,
                          *runner);
    st.level.restore(s.out);
  }
};

}  // namespace

StagedConsts staged_consts(const KalmanDgParams& p) noexcept {
  StagedConsts c{};
  set_filter_consts(c, p);
  c.edge = static_cast<float>(p.edge_weight);
  c.revert = p.mean_revert;
  c.gate_on_mean = p.gate_on_mean;
  c.predict = p.gate_predict;
  return c;
}

IRNUC_REGISTER_METHOD(KalmanDg, kalman_dg)

}  // namespace detail
}  // namespace irnuc
