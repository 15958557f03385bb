// SPDX-License-Identifier: Apache-2.0
// The `kalman` method: parameters, data-derived defaults and the banded run of the kernel.
#include "irnuc/kalman.hpp"

#include <algorithm>
#include <memory>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/kalman_params_common.hpp"
#include "engine/kalman_rules.hpp"
#include "engine/kalman_state.hpp"
#include "framework/state_bounds.hpp"
#include "framework/thread_pool.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

const ParamTable<KalmanParams>& KalmanParams::table() {
  static const ParamTable<KalmanParams> t = [] {
    ParamTable<KalmanParams> tab;
    detail::add_kalman_common(tab);
    detail::add_threads(tab);
    return tab;
  }();
  return t;
}

namespace detail {
namespace {

struct Kalman {
  static constexpr MethodMeta meta{
      "kalman",
      "per-pixel Kalman filter of gain and bias with a local-mean irradiance (the paper)",
      "S. K. Sobarzo, S. N. Torres, Real-Time Kalman Filtering for Nonuniformity Correction on "
      "Infrared Image Sequences: Performance and Analysis, CIARP 2005, LNCS 3773, eqs 1-7",
      nullptr,
      /*warm_start=*/true,
      /*needs_calibration=*/false,
      kKalmanDiagnostics};
  using Params = KalmanParams;
  // A, B and the three covariances (learnt), frame 0's Y₀ and Y₀ − T while a default is derived,
  // the workspaces of the bands.
  static WorkingBytes working_bytes(int w, int h, const Params& p) {
    const bool derive = !p.gain_sigma || !p.bias_sigma || !p.noise_var;
    return {plane_bytes(w, h, (5 + (derive ? 2 : 0)) * sizeof(float)) + 8u * w +
                row_buffer_bytes(w, h, worker_threads(p.threads), p.mask / 2),
            plane_bytes(w, h, 5 * sizeof(float))};
  }
  // T is the mean of the raw input over the (clipped) window: with the derived parameters
  // fixed, an output pixel depends on the input within mask/2 pixels only.
  static int halo(const ParamMap& p) { return static_cast<int>(p.at("mask")) / 2; }

  struct State {
    bool initialised = false;
    Frame<float> a, b, paa, pab, pbb;
    KalmanConsts consts{};
    InputLevel level;  // c subtracted from the input (kalman_state.hpp), fixed on frame 0
    void visit(StateVisitor& v, Params& p) {
      v.started("initialised", initialised);
      visit_kalman_auto(v, p);
      visit_kalman_planes(v, a, b, paa, pab, pbb);
      const KalmanConsts want = initialised ? consts_of(p) : KalmanConsts{};
      visit_filter_consts(v, consts, want);
      v.derived("c-radius", consts.radius, want.radius, "mask");
      v.scalar("input-level", level.c, state_bounds::kLevelBounds);
    }
  };
  // The kernel's constants from the resolved parameters.
  static KalmanConsts consts_of(const Params& p) noexcept {
    KalmanConsts c{};
    set_filter_consts(c, p);
    c.radius = p.mask / 2;
    return c;
  }
  State state;
  std::vector<KalmanWorkspace> ws;      // one per participant of the pool
  std::vector<KalmanRowSums> row_sums;  // per row: the diagnostics reduce in row order
  std::unique_ptr<ThreadPool> pool;     // null when running on the caller's thread only
  int bands = 1;
  // Frame 0's derived defaults (Y₀ as float, then T and Y₀ − T): allocated only when a default
  // is derived, released after it.
  Frame<float> y0, d0;
  std::vector<double> colsum;

  void init(const MethodSetup<Params>& s) {
    const int w = s.width, h = s.height;
    for (Frame<float>* f : {&state.a, &state.b, &state.paa, &state.pab, &state.pbb})
      *f = Frame<float>(w, h);
    fill_unstarted_gain(state.a);
    const int threads = worker_threads(s.params.threads);
    bands = row_bands(h, threads, s.params.mask / 2);
    for (int i = 0; i < threads; ++i) ws.emplace_back(w, s.params.mask / 2);
    row_sums.assign(static_cast<std::size_t>(h), {});
    if (threads > 1) pool = std::make_unique<ThreadPool>(threads);
    const Params& p = s.params;
    if (!p.gain_sigma || !p.bias_sigma || !p.noise_var) {
      y0 = Frame<float>(w, h);
      d0 = Frame<float>(w, h);
      colsum.assign(static_cast<std::size_t>(w), 0.0);
    }
  }

  // Derived defaults come from the first frame; the filter starts at x0 = [1, 0].
  void start(MethodStep<Params>& s) {
    Params& p = s.params;
    auto& st = state;
    Frame0Scale f0{0.5, 0};
    if (!p.gain_sigma || !p.bias_sigma || !p.noise_var) {
      to_float(s.in, y0.view());
      f0 = frame0_scale(y0.data(), d0.data(), d0.data(), colsum.data(), s.width, s.height,
                        p.mask / 2);
    }
    resolve_kalman_auto(p, f0.s, f0.mean_t);
    release_scratch();
    const std::size_t n = st.a.pixels();
    reset_kalman_state(st.a.data(), st.b.data(), st.paa.data(), st.pab.data(), st.pbb.data(), n,
                       *p.gain_sigma, *p.bias_sigma);
    st.consts = consts_of(p);
    st.initialised = true;
    if (s.warm) {
      apply_warm_start(*s.warm, st.a.data(), st.b.data(), st.paa.data(), st.pbb.data(), n);
      st.level.shift_bias(st.a.data(), st.b.data(), n);
    }
  }

  void step(MethodStep<Params>& s) {
    auto& st = state;
    const int w = s.width, h = s.height;
    if (!st.initialised) st.level.choose(s.in);
    s.in = st.level.apply(s.in);
    if (!st.initialised) start(s);
    const Params& p = s.params;
    // Probe gains need the pre-update covariance: computed from it before the kernel runs, with
    // the local mean at the probe recomputed directly (one window, O(mask²)).
    ProbeGain probe_k{};
    const int px = p.probe_x, py = p.probe_y;
    if (px >= 0) {
      const int r = st.consts.radius;
      const WindowSums ws0 = window_sums(s.in, std::max(0, px - r), std::min(w - 1, px + r),
                                         std::max(0, py - r), std::min(h - 1, py + r));
      const double t = static_cast<float>(ws0.sum / ws0.count);
      probe_k = probe_gain(st.paa(px, py), st.pab(px, py), st.pbb(px, py), t, st.consts.r,
                           st.consts.alpha, st.consts.beta);
    }
    KalmanPlanes planes{
        st.a.data(), st.b.data(), st.paa.data(), st.pab.data(), st.pbb.data(), w, h};
    KalmanRowSums* rs = row_sums.data();
    if (!pool) {
      kalman_band(s.in, s.out, planes, st.consts, 0, h, ws[0], rs);
    } else {
      const int nb = bands;
      auto band = [&](int b, int who) noexcept {
        const int y0r = static_cast<int>(static_cast<long long>(b) * h / nb);
        const int y1r = static_cast<int>(static_cast<long long>(b + 1) * h / nb);
        kalman_band(s.in, s.out, planes, st.consts, y0r, y1r, ws[static_cast<std::size_t>(who)],
                    rs);
      };
      pool->run(nb, band);
    }
    KalmanRowSums sums;
    for (int y = 0; y < h; ++y) add_filter_sums(sums, rs[y]);
    set_kalman_means(s.diag, sums, static_cast<double>(w) * h);
    if (px >= 0) set_probe(s.diag, st.paa(px, py), st.pbb(px, py), probe_k);
    st.level.restore(s.out);
  }

  CorrectorState view() const {
    return {state.a.view(), state.b.view(), state.paa.view(), state.pab.view(), state.pbb.view()};
  }
  // The window radius sizes the kernel's workspaces (built from the trusted mask at
  // construction): it is derived again, never taken from the file.
  void loaded(Params& p) {
    if (!state.initialised) return;
    state.consts.radius = p.mask / 2;
    state.level.check_loaded();
    release_scratch();
  }
  void release_scratch() noexcept {
    for (Frame<float>* f : {&y0, &d0}) *f = Frame<float>();
    std::vector<double>().swap(colsum);
  }
};

}  // namespace

IRNUC_REGISTER_METHOD(Kalman, kalman)

}  // namespace detail
}  // namespace irnuc
