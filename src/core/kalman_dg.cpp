// SPDX-License-Identifier: Apache-2.0
// The `kalman-dg` method: the paper's filter plus a temporal gate against ghosting, a gain that
// reverts to 1, edge-aware R, a border-symmetric local mean (the staged kernel, SIMD and
// threaded) and a motion-gated column/row destriping stage on the output.
#include "irnuc/kalman_dg.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "irnuc/boxmean.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "kalman_kernel.hpp"
#include "kalman_params_common.hpp"
#include "kalman_staged.hpp"
#include "kalman_state.hpp"
#include "method_def.hpp"

namespace irnuc {

const ParamTable<KalmanDgParams>& KalmanDgParams::table() {
  using P = KalmanDgParams;
  static const ParamTable<P> t = [] {
    const auto gated = [](const P& p) { return !p.gate || *p.gate > 0; };
    ParamTable<P> tab;
    detail::add_kalman_common(
        tab);  // all of kalman's but `threads`: this method is single-threaded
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
    detail::add_border_and_destripe(tab);
    return tab;
  }();
  return t;
}

namespace detail {
MethodInfo kalman_dg_method() {
  MethodInfo m = define_method<KalmanDgParams, KalmanDgCorrector>(
      "kalman-dg",
      "the paper's Kalman filter with de-ghosting: temporal update gate, gain reverting to 1, "
      "edge-aware noise, border-symmetric local mean",
      "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-dg");
  m.whole_frame_stage =
      "the edge-term reference s^2 (1.4826 MAD of Y - T over the whole first frame) and the "
      "destriping stage (column means over the whole frame)";
  return m;
}
}  // namespace detail

struct KalmanDgCorrector::Impl {
  Frame<float> a, b, paa, pab, pbb, yref, tref;  // yref/tref: Y and T at the last update
  Frame<float> y;            // f32 input with non-finite samples replaced; frame 1 as float
  Frame<float> tmp;          // scratch for the medians of the first two frames
  detail::WindowBounds win;  // kalman-dg's border-symmetric window
  std::unique_ptr<detail::StagedRunner> runner;
  std::unique_ptr<detail::Destriper> destriper;
  detail::StagedConsts consts{};
  bool initialised = false;
  int probe_x = -1, probe_y = -1;
  std::unique_ptr<Calibration> warm;  // applied on the first frame
};

namespace {

template <class T>
void load_t(ConstView<T> in, float* y, const float* yref, int w, int y0, int y1) noexcept {
  for (int yy = y0; yy < y1; ++yy) {
    const T* row = in.row(yy);
    float* o = y + static_cast<std::size_t>(yy) * w;
    const float* ref = yref + static_cast<std::size_t>(yy) * w;
    for (int x = 0; x < w; ++x) {
      const float v = static_cast<float>(row[x]);
      // The Corrector's bad-pixel stage has already replaced NaN/Inf samples; this guard only
      // keeps the kernel safe should it ever be called without it.
      o[x] = std::isfinite(v) ? v : ref[x];
    }
  }
}

// Median of v[0..n) (reorders v). n > 0.
float median(float* v, std::size_t n) noexcept {
  float* mid = v + n / 2;
  std::nth_element(v, mid, v + n);
  return *mid;
}

}  // namespace

KalmanDgCorrector::KalmanDgCorrector(int width, int height, const KalmanDgParams& params)
    : Corrector(width, height), p_(params), impl_(std::make_unique<Impl>()) {
  KalmanDgParams::table().validate("kalman-dg", p_);
  auto& m = *impl_;
  for (Frame<float>* f : {&m.a, &m.b, &m.paa, &m.pab, &m.pbb, &m.yref, &m.tref, &m.y, &m.tmp})
    *f = Frame<float>(width, height);
  const int r = p_.mask / 2;
  m.win = detail::WindowBounds(width, height, r, p_.border_radius);
  m.runner = std::make_unique<detail::StagedRunner>(width, height, r, p_.edge_weight > 0, 0);
  m.destriper = std::make_unique<detail::Destriper>(width, height);
  if (detail::check_probe("kalman-dg", p_.probe_x, p_.probe_y, width, height)) {
    m.probe_x = p_.probe_x;
    m.probe_y = p_.probe_y;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  diag_ = {nan, nan, nan, nan, nan, nan, nan, nan};
}

KalmanDgCorrector::~KalmanDgCorrector() = default;

void KalmanDgCorrector::step(AnyConstView in, FrameView<float> out) {
  auto& m = *impl_;
  const int w = width_, h = height_;
  const std::size_t npx = m.a.pixels();
  // The kernel reads the samples directly; f32 input goes through a copy whose non-finite
  // samples are replaced by the pixel's last accepted value, so one bad sample does not spread
  // through the window sums.
  AnyConstView src = in;
  if (in.type == PixelType::f32 || frames() == 1) {
    m.runner->for_bands([&](int y0, int y1, int) noexcept {
      switch (in.type) {
        case PixelType::u8:
          load_t(in.as<std::uint8_t>(), m.y.data(), m.yref.data(), w, y0, y1);
          break;
        case PixelType::u16:
          load_t(in.as<std::uint16_t>(), m.y.data(), m.yref.data(), w, y0, y1);
          break;
        case PixelType::f32: load_t(in.as<float>(), m.y.data(), m.yref.data(), w, y0, y1); break;
      }
    });
    if (in.type == PixelType::f32) src = m.y.view();
  }

  if (!m.initialised) {
    // The kalman auto rules, on the paper's clipped window: s = 1.4826·MAD(Y − T) of frame 0.
    box_mean(src, m.tmp.view(), p_.mask / 2);
    if (in.type != PixelType::f32) to_float(in, m.y.view());
    double tsum = 0;
    for (std::size_t i = 0; i < npx; ++i) {
      const float t = m.tmp.data()[i];
      m.tmp.data()[i] = m.y.data()[i] - t;
      tsum += t;
    }
    const double mean_t = tsum / static_cast<double>(npx);
    const float med = median(m.tmp.data(), npx);
    for (std::size_t j = 0; j < npx; ++j) m.tmp.data()[j] = std::fabs(m.tmp.data()[j] - med);
    double s = 1.4826 * static_cast<double>(median(m.tmp.data(), npx));
    if (!(s > 0.5)) s = 0.5;  // a uniform frame carries no scale: one quantisation step
    detail::resolve_kalman_auto(p_, s, mean_t);
    const double r = *p_.noise_var;
    detail::reset_kalman_state(m.a.data(), m.b.data(), m.paa.data(), m.pab.data(), m.pbb.data(),
                               npx, *p_.gain_sigma, *p_.bias_sigma);
    auto& c = m.consts;
    c.alpha = static_cast<float>(p_.alpha);
    c.beta = static_cast<float>(p_.beta);
    c.r = static_cast<float>(r);
    c.q_a = static_cast<float>(*p_.q_gain);
    c.q_b = static_cast<float>(*p_.q_bias);
    c.revert = p_.mean_revert;
    c.gate_on_mean = p_.gate_on_mean;
    c.predict = p_.gate_predict;
    c.edge = static_cast<float>(p_.edge_weight);
    c.s2 = static_cast<float>(s * s);
    c.win = &m.win;
    m.initialised = true;
    if (m.warm)
      detail::apply_warm_start(*m.warm, m.a.data(), m.b.data(), m.paa.data(), m.pbb.data(), npx);
  } else if (frames() == 1 && !p_.gate) {
    // Temporal noise σ_t from the first frame pair, as 1.4826·MAD/2 of the horizontal
    // differences of ΔY = Y_1 − Y_0: the static nonuniformity cancels in ΔY, a global offset
    // change and smooth scene motion cancel in its differences, and the MAD ignores the edges
    // that moved. The local mean's noise is that over √(window pixels).
    std::size_t j = 0;
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x + 1 < w; ++x) {
        const std::size_t k = static_cast<std::size_t>(yy) * w + x;
        const float d0 = m.y.data()[k] - m.yref.data()[k];
        const float d1 = m.y.data()[k + 1] - m.yref.data()[k + 1];
        m.tmp.data()[j++] = std::fabs(d1 - d0);
      }
    double sig = j ? 1.4826 * static_cast<double>(median(m.tmp.data(), j)) / 2.0 : 0.0;
    sig = std::max(sig, 0.5);  // below a quantisation step the data cannot tell
    p_.gate = 4.0 * sig;       // noise alone opens a 4σ gate on 0.5% of pixel-frames
  }
  // Frame 0 always updates (the gate has no reference yet); frame 1 needs the derived gate.
  const bool gating = frames() > 0 && p_.gate.value_or(0.0) > 0;
  m.consts.gate = gating ? static_cast<float>(*p_.gate) : 0.0f;

  // Probe gains need the pre-update state: computed before the kernel runs, directly from the
  // probe's window (O(mask²)).
  double probe_ka = 0, probe_kb = 0;
  if (m.probe_x >= 0) {
    const int px = m.probe_x, py = m.probe_y;
    const int xa = m.win.xlo[px], xb = m.win.xhi[px], ya = m.win.ylo[py], yb = m.win.yhi[py];
    double sum = 0, sq = 0;
    for (int yy = ya; yy <= yb; ++yy)
      for (int xx = xa; xx <= xb; ++xx) {
        double v = 0;
        switch (src.type) {
          case PixelType::u8: v = src.as<std::uint8_t>()(xx, yy); break;
          case PixelType::u16: v = src.as<std::uint16_t>()(xx, yy); break;
          case PixelType::f32: v = src.as<float>()(xx, yy); break;
        }
        sum += v;
        sq += v * v;
      }
    const double cnt = static_cast<double>(xb - xa + 1) * (yb - ya + 1);
    const float t = static_cast<float>(sum / cnt);
    const std::size_t i = static_cast<std::size_t>(py) * w + px;
    float yv = 0;
    switch (src.type) {
      case PixelType::u8: yv = src.as<std::uint8_t>()(px, py); break;
      case PixelType::u16: yv = src.as<std::uint16_t>()(px, py); break;
      case PixelType::f32: yv = src.as<float>()(px, py); break;
    }
    const auto& c = m.consts;
    const float thr =
        c.gate_on_mean ? c.gate * m.win.inv_sqrt_w[px] * m.win.inv_sqrt_h[py] : c.gate;
    const float watched = c.gate_on_mean ? t : yv,
                ref = c.gate_on_mean ? m.tref.data()[i] : m.yref.data()[i];
    if (c.gate <= 0 || std::fabs(watched - ref) > thr) {
      double r = c.r;
      if (c.edge > 0) {
        const double mt = sum / cnt, excess = sq / cnt - mt * mt - static_cast<double>(c.s2);
        if (excess > 0) r = static_cast<float>(c.r + c.edge * excess);
      }
      const double paa = m.paa.data()[i], pab = m.pab.data()[i], pbb = m.pbb.data()[i];
      const double u = paa * t + pab, v = pab * t + pbb, f = std::max(t * u + v + r, r);
      probe_ka = c.alpha * u / f;
      probe_kb = c.beta * v / f;
    }
  }

  detail::StagedPlanes planes{
      {m.a.data(), m.b.data(), m.paa.data(), m.pab.data(), m.pbb.data(), w, h},
      m.yref.data(),
      m.tref.data(),
      nullptr};
  const detail::StagedTotals tot = m.runner->run(src, {}, out, planes, m.consts);
  const double n = static_cast<double>(npx);
  diag_.mean_p_gain = tot.p_a / n;
  diag_.mean_p_bias = tot.p_b / n;
  diag_.mean_k_gain = tot.k_a / n;
  diag_.mean_k_bias = tot.k_b / n;
  if (m.probe_x >= 0) {
    diag_.probe_p_gain = m.paa(m.probe_x, m.probe_y);
    diag_.probe_p_bias = m.pbb(m.probe_x, m.probe_y);
    diag_.probe_k_gain = probe_ka;
    diag_.probe_k_bias = probe_kb;
  }
  updated_fraction_ = static_cast<double>(tot.updated) / n;
  if (p_.destripe > 0) destripe(out);
}

void KalmanDgCorrector::destripe(FrameView<float> out) noexcept {
  // The stage learns from frames where the gate let pixels through, i.e. the scene moved: scene
  // columns then pass over different sensor columns and average out of S, while the fixed
  // column pattern does not. Frame 0 (always "updated") teaches nothing.
  impl_->destriper->apply(out, updated_fraction_, frames() > 0, p_.destripe, p_.destripe_rows,
                          *impl_->runner);
}

CorrectorState KalmanDgCorrector::state() const {
  const auto& m = *impl_;
  return {m.a.view(), m.b.view(), m.paa.view(), m.pab.view(), m.pbb.view()};
}

void KalmanDgCorrector::learnt_planes(LearntPlanes& planes) {
  auto& m = *impl_;
  for (Frame<float>* f : {&m.a, &m.b, &m.paa, &m.pab, &m.pbb, &m.yref, &m.tref})
    planes.add(f->data());
}

ParamMap KalmanDgCorrector::effective_params() const { return KalmanDgParams::table().write(p_); }

void KalmanDgCorrector::visit_state(StateVisitor& v) {
  detail::visit_staged_method(v, *impl_, p_, updated_fraction_);
}

void KalmanDgCorrector::state_loaded() { detail::staged_state_loaded(*impl_); }

void KalmanDgCorrector::warm_start(const Calibration& cal) {
  detail::check_warm_start("kalman-dg", frames(), width_, height_, cal);
  impl_->warm = std::make_unique<Calibration>(Calibration{cal.gain.clone(), cal.offset.clone()});
}

}  // namespace irnuc
