// SPDX-License-Identifier: Apache-2.0
// The `kalman-robust` method (the default): the paper's filter on the staged kernel with a
// motion gate, mean-reverting gain, edge-aware R, a limited innovation, a state guard, a bounded
// output and the destriping stage, SIMD and threaded.
#include "irnuc/kalman_robust.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/kalman_params_common.hpp"
#include "engine/kalman_rules.hpp"
#include "engine/kalman_staged.hpp"
#include "engine/rival_filters.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

const ParamTable<KalmanRobustParams>& KalmanRobustParams::table() {
  using P = KalmanRobustParams;
  static const ParamTable<P> t = detail::staged_kalman_table<P>([](ParamTable<P>& tab) {
    const auto gated = [](const P& p) { return !p.gate || *p.gate > 0; };
    tab.add(
        "gate", &P::gate, 0.0, 1e7,
        "temporal gate g (DN of pixel noise): a pixel updates only when its local mean T "
        "moved by more than g/sqrt(window pixels) since its last update, so a still "
        "scene never teaches the filter; 0 disables",
        "6 * sigma_t, sigma_t = max(0.5, 1.4826 * MAD(horizontal differences of Y_1 - Y_0) / 2)");
    tab.add("edge-weight", &P::edge_weight, 0.0, 1e4,
            "c in R_eff = R + c * max(0, var_w(Y) - s2), s2 = max(s^2, median window variance of "
            "the first frame): less trust in the local mean where the window holds scene "
            "structure; 0 disables");
    tab.add("gate-structure", &P::gate_structure, 0.0, 100.0,
            "the gate threshold on T grows by this times the scene's own spread in the "
            "window, sqrt(max(0, var_w(Y) - s2)): at an edge T must move by that fraction of "
            "the local contrast (about gate-structure * mask/2 pixels of scene motion) since "
            "the last update, so jitter and small motion do not teach edges; 0 disables")
        .used_if(gated, "when gate = 0");
    tab.add("flat-structure", &P::flat_structure, 0.0, 1e3,
            "a window counts as flat (no scene structure) when var_w(Y) - s2 <= this times s2; "
            "flat windows of a moving frame update even when their own T did not move");
    tab.add("first-noise-scale", &P::first_noise_scale, 1e-3, 1.0,
            "R is scaled by this on the first frame, which then removes more of the pattern "
            "(the edge term still protects scene structure)");
    tab.add("first-edge-scale", &P::first_edge_scale, 1e-3, 1.0,
            "edge-weight is scaled by this on the first frame, which then removes more of the "
            "pattern next to scene structure (at the cost of some scene learnt there, which later "
            "motion unlearns)")
        .used_if([](const P& p) { return p.edge_weight > 0; }, "when edge-weight = 0");
    tab.add("motion-fraction", &P::motion_fraction, 0.0, 1.0,
            "a frame counts as moving when the gate opened on at least this share of the "
            "pixels in the previous frame; in a moving frame, pixels with a flat window (see "
            "flat-structure) update even when their own T did not move; 1 disables");
    tab.add("innovation-limit", &P::innovation_limit, 0.0, 1e3,
            "the innovation Y - (A T + B) is clamped to +-limit * sqrt(R) before the update, "
            "so moving edges and outliers teach little; 0 disables");
  });
  return t;
}

namespace detail {
namespace {

void scan(ConstView<float> in, int y0, int y1, float& lo, float& hi) noexcept {
  float l = HUGE_VALF, h = -HUGE_VALF;
  for (int yy = y0; yy < y1; ++yy) {
    const float* row = in.row(yy);
    for (int x = 0; x < in.width; ++x) {
      l = std::min(l, row[x]);
      h = std::max(h, row[x]);
    }
  }
  lo = l;
  hi = h;
}

struct KalmanRobust : StagedMethodBase {
  static constexpr MethodMeta meta{
      "kalman-robust",
      "the default: the paper's Kalman filter with a structure-aware motion gate, gain "
      "reverting to 1, edge-aware noise, bounded output and destriping; SIMD, threaded",
      "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-robust",
      "per-frame whole-frame statistics: the output bound (frame range), the moving-frame test "
      "(share of pixels updated), the structure reference s2 (median over the first frame) and "
      "the destriping stage (column and row means)",
      /*warm_start=*/true,
      /*needs_calibration=*/false,
      kGatedKalmanDiagnostics};
  using Params = KalmanRobustParams;
  // The staged filter: A, B, the three covariances and the gate's Y and T references (learnt),
  // frames 0 and 1 as float and their median scratch, frame 0's window means t0, the bands'
  // workspaces and the destriping sums.
  static WorkingBytes working_bytes(int w, int h, const Params& p) {
    return {plane_bytes(w, h, 10 * sizeof(float)) + 64u * (static_cast<std::uint64_t>(w) + h) +
                row_buffer_bytes(w, h, worker_threads(p.threads), p.mask / 2 + p.border_radius),
            plane_bytes(w, h, 7 * sizeof(float))};
  }
  Frame<float> t0;  // frame 0's window means (allocated with the corrector, released after)
  struct Range {
    float lo, hi;
  };
  std::vector<Range> ranges;  // per band of the pre-pass

  void init(const MethodSetup<Params>& s) {
    const Params& p = s.params;
    allocate(s.width, s.height, p.mask / 2, p.border_radius, p.edge_weight > 0, p.threads,
             p.destripe > 0);
    t0 = Frame<float>(s.width, s.height);
    ranges.resize(static_cast<std::size_t>(runner->bands()));
  }

  // Frame 0: the kalman auto rules on the paper's clipped window, then the structure reference
  // s2 of the edge term, the gate's structure term and the flat test: the median over the frame
  // of the window variance var_w(Y_0). It holds the pattern and the typical texture, whatever
  // their distribution (a strong column pattern has a heavy tail that 1.4826·MAD of Y − T
  // underestimates), so only windows with more than typical structure count as edges.
  void start(MethodStep<Params>& s) {
    Params& p = s.params;
    auto& st = state;
    const int w = s.width, h = s.height, r = p.mask / 2;
    const std::size_t npx = static_cast<std::size_t>(w) * h;
    const Frame0Scale f0 = frame0(s.in, r);
    st.start(p, f0.s, f0.mean_t, win, s.warm);
    auto& c = st.consts;
    box_mean_plane(y.data(), t0.data(), w, h, r, colsum.data());  // E_w[Y]
    for (std::size_t i = 0; i < npx; ++i) y.data()[i] *= y.data()[i];
    box_mean_plane(y.data(), tmp.data(), w, h, r, colsum.data());  // E_w[Y²]
    for (std::size_t i = 0; i < npx; ++i) {
      const double t = t0.data()[i];
      tmp.data()[i] = static_cast<float>(std::max(0.0, tmp.data()[i] - t * t));
    }
    const double v = median_inplace(tmp.data(), npx);
    c.s2 = static_cast<float>(std::max(v, f0.s * f0.s));
    t0 = Frame<float>();
  }

  void step(MethodStep<Params>& s) {
    Params& p = s.params;
    auto& st = state;
    const int w = s.width;

    // f32 input: a pre-pass finds the range of the samples (the output bound; the bad-pixel
    // stage has replaced non-finite ones). u8/u16: the kernel reports their range.
    float lo = HUGE_VALF, hi = -HUGE_VALF;
    if (s.in.type == PixelType::f32) {
      runner->for_bands([&](int y0, int y1, int b) noexcept {
        auto& r = ranges[static_cast<std::size_t>(b)];
        scan(s.in.as<float>(), y0, y1, r.lo, r.hi);
      });
      for (const auto& r : ranges) {
        lo = std::min(lo, r.lo);
        hi = std::max(hi, r.hi);
      }
    }

    if (!st.initialised) {
      start(s);
    } else if (s.frame == 1 && !p.gate) {
      // T − T_ref holds the noise of both: 6σ/√N is a 4.2σ event of noise alone.
      p.gate = 6.0 * sigma_t(s.in);
    }
    auto& c = st.consts;
    st.set_gate(p.gate, s.frame);
    c.flat_open = s.frame >= 2 && p.motion_fraction < 1 && st.updated_fraction >= p.motion_fraction;
    c.flat_r = c.r + c.edge * c.s2 * static_cast<float>(p.flat_structure);
    const bool bounded = s.in.type == PixelType::f32;  // else the bound is applied after the kernel
    c.out_lo = bounded ? lo - (hi - lo) : -HUGE_VALF;
    c.out_hi = bounded ? hi + (hi - lo) : HUGE_VALF;

    // K of the probe from the pre-update covariance (as if its gate were open).
    ProbeGain probe_k{0, 0};
    const int px = p.probe_x, py = p.probe_y;
    if (px >= 0) {
      const std::size_t i = static_cast<std::size_t>(py) * w + px;
      probe_k = probe_gain(st.paa.data()[i], st.pab.data()[i], st.pbb.data()[i], st.tref.data()[i],
                           c.r, c.alpha, c.beta);
    }

    StagedConsts fc = c;
    // The first frame has no motion to wait for: it teaches the pattern of flat windows with
    // more trust (R scaled), the edge term still protecting structure.
    if (s.frame == 0) {
      fc.r *= static_cast<float>(p.first_noise_scale);
      fc.edge *= static_cast<float>(p.first_edge_scale);
    }
    const StagedTotals tot = run_frame(s, fc, probe_k);
    // The output bound [min − range, max + range] of the frame's (finite) samples.
    if (!bounded) {
      lo = tot.y_lo;
      hi = tot.y_hi;
    }
    const float olo = lo - (hi - lo), ohi = hi + (hi - lo);
    if (p.destripe > 0) {
      st.destriper->apply(s.out, st.updated_fraction, s.frame > 0, p.destripe, p.destripe_rows,
                          *runner, olo, ohi, runner->rows(), runner->column_partials(),
                          runner->bands());
    } else if (!bounded) {
      runner->for_bands([&](int y0, int y1, int) noexcept {
        for (int yy = y0; yy < y1; ++yy) {
          float* o = s.out.row(yy);
          for (int x = 0; x < w; ++x) o[x] = std::min(std::max(o[x], olo), ohi);
        }
      });
    }
  }

  void loaded(Params& p) {
    StagedMethodBase::loaded(p);
    if (state.initialised) t0 = Frame<float>();
  }
};

}  // namespace

StagedConsts staged_consts(const KalmanRobustParams& p) noexcept {
  StagedConsts c{};
  set_filter_consts(c, p);
  c.edge = static_cast<float>(p.edge_weight);
  c.revert = true;
  c.gate_on_mean = true;
  c.predict = false;
  c.clamp = static_cast<float>(p.innovation_limit * std::sqrt(value_or_nan(p.noise_var)));
  c.gate_structure = static_cast<float>(p.gate_structure);
  return c;
}

IRNUC_REGISTER_METHOD(KalmanRobust, kalman_robust)

}  // namespace detail
}  // namespace irnuc
