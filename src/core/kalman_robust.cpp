// SPDX-License-Identifier: Apache-2.0
// The `kalman-robust` method (the default): the paper's filter on the staged kernel with a
// motion gate, mean-reverting gain, edge-aware R, a limited innovation, a state guard, a bounded
// output and the destriping stage, SIMD and threaded.
#include "irnuc/kalman_robust.hpp"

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

const ParamTable<KalmanRobustParams>& KalmanRobustParams::table() {
  using P = KalmanRobustParams;
  static const ParamTable<P> t = [] {
    const auto gated = [](const P& p) { return !p.gate || *p.gate > 0; };
    ParamTable<P> tab;
    detail::add_kalman_common(tab);
    tab.add("threads", &P::threads, 0, 256, "worker threads; 0 uses every hardware thread")
        .shared();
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
    detail::add_border_and_destripe(tab);
    return tab;
  }();
  return t;
}

namespace detail {
MethodInfo kalman_robust_method() {
  MethodInfo m = define_method<KalmanRobustParams, KalmanRobustCorrector>(
      "kalman-robust",
      "the default: the paper's Kalman filter with a structure-aware motion gate, gain "
      "reverting to 1, edge-aware noise, bounded output and destriping; SIMD, threaded",
      "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-robust");
  m.whole_frame_stage =
      "per-frame whole-frame statistics: the output bound (frame range), the moving-frame test "
      "(share of pixels updated), the structure reference s2 (median over the first frame) and the "
      "destriping stage (column and row means)";
  return m;
}
}  // namespace detail

struct KalmanRobustCorrector::Impl {
  Frame<float> a, b, paa, pab, pbb, yref, tref;
  Frame<float> y;    // frame 0 and frame 1 as float
  Frame<float> tmp;  // scratch for the medians of the first two frames
  detail::WindowBounds win;
  std::unique_ptr<detail::StagedRunner> runner;
  std::unique_ptr<detail::Destriper> destriper;
  detail::StagedConsts consts{};
  struct Range {
    float lo, hi;
  };
  std::vector<Range> ranges;  // per band of the pre-pass
  bool initialised = false;
  int probe_x = -1, probe_y = -1;
  std::unique_ptr<Calibration> warm;  // applied on the first frame
};

namespace {

float median(float* v, std::size_t n) noexcept {
  float* mid = v + n / 2;
  std::nth_element(v, mid, v + n);
  return *mid;
}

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

}  // namespace

KalmanRobustCorrector::KalmanRobustCorrector(int width, int height,
                                             const KalmanRobustParams& params)
    : Corrector(width, height), p_(params), impl_(std::make_unique<Impl>()) {
  KalmanRobustParams::table().validate("kalman-robust", p_);
  auto& m = *impl_;
  for (Frame<float>* f : {&m.a, &m.b, &m.paa, &m.pab, &m.pbb, &m.yref, &m.tref, &m.y, &m.tmp})
    *f = Frame<float>(width, height);
  const int r = p_.mask / 2;
  m.win = detail::WindowBounds(width, height, r, p_.border_radius);
  m.runner = std::make_unique<detail::StagedRunner>(width, height, r, p_.edge_weight > 0,
                                                    p_.threads, p_.destripe > 0);
  m.destriper = std::make_unique<detail::Destriper>(width, height);
  m.ranges.resize(static_cast<std::size_t>(m.runner->bands()));
  if (detail::check_probe("kalman-robust", p_.probe_x, p_.probe_y, width, height)) {
    m.probe_x = p_.probe_x;
    m.probe_y = p_.probe_y;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  diag_ = {nan, nan, nan, nan, nan, nan, nan, nan};
}

KalmanRobustCorrector::~KalmanRobustCorrector() = default;

void KalmanRobustCorrector::step(AnyConstView in, FrameView<float> out) {
  auto& m = *impl_;
  const int w = width_, h = height_;
  const std::size_t npx = m.a.pixels();

  // f32 input: a pre-pass finds the range of the samples (the output bound; the bad-pixel stage
  // has replaced non-finite ones). u8/u16: the kernel reports their range.
  float lo = HUGE_VALF, hi = -HUGE_VALF;
  if (in.type == PixelType::f32) {
    m.runner->for_bands([&](int y0, int y1, int b) noexcept {
      auto& r = m.ranges[static_cast<std::size_t>(b)];
      scan(in.as<float>(), y0, y1, r.lo, r.hi);
    });
    for (const auto& r : m.ranges) {
      lo = std::min(lo, r.lo);
      hi = std::max(hi, r.hi);
    }
  }

  // Non-finite samples never reach here: the Corrector's bad-pixel stage replaced them.
  AnyConstView src = in;
  const ConstView<float> obs;
  if (m.initialised && frames() == 1) {
    to_float(in, m.y.view());
  }

  if (!m.initialised) {
    // The kalman auto rules, on the paper's clipped window: s = 1.4826·MAD(Y − T) of frame 0.
    box_mean(src, m.tmp.view(), p_.mask / 2);
    if (src.data == in.data) to_float(in, m.y.view());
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
    if (!(s > 0.5)) s = 0.5;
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
    c.revert = true;
    c.gate_on_mean = true;
    c.predict = false;
    c.edge = static_cast<float>(p_.edge_weight);
    // The structure reference s2 of the edge term, the gate's structure term and the flat test:
    // the median over the frame of the window variance var_w(Y_0). It holds the pattern and the
    // typical texture, whatever their distribution (a strong column pattern has a heavy tail
    // that 1.4826·MAD of Y − T underestimates), so only windows with more than typical
    // structure count as edges.
    {
      Frame<float>& yy = m.y;  // Y_0 as float (set above)
      Frame<float> sq(w, h), msq(w, h), mt(w, h);
      for (std::size_t i = 0; i < npx; ++i) sq.data()[i] = yy.data()[i] * yy.data()[i];
      box_mean(yy.view(), mt.view(), p_.mask / 2);
      box_mean(sq.view(), msq.view(), p_.mask / 2);
      for (std::size_t i = 0; i < npx; ++i) {
        const double t = mt.data()[i];
        m.tmp.data()[i] = static_cast<float>(std::max(0.0, msq.data()[i] - t * t));
      }
      const double v = median(m.tmp.data(), npx);
      c.s2 = static_cast<float>(std::max(v, s * s));
    }
    c.clamp = static_cast<float>(p_.innovation_limit * std::sqrt(r));
    c.gate_structure = static_cast<float>(p_.gate_structure);
    c.win = &m.win;
    m.initialised = true;
    if (m.warm)
      detail::apply_warm_start(*m.warm, m.a.data(), m.b.data(), m.paa.data(), m.pbb.data(), npx);
  } else if (frames() == 1 && !p_.gate) {
    // σ_t from the first frame pair, as kalman-dg: 1.4826·MAD/2 of the horizontal differences
    // of Y_1 − Y_0.
    std::size_t j = 0;
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x + 1 < w; ++x) {
        const std::size_t k = static_cast<std::size_t>(yy) * w + x;
        const float d0 = m.y.data()[k] - m.yref.data()[k];
        const float d1 = m.y.data()[k + 1] - m.yref.data()[k + 1];
        if (std::isfinite(d1 - d0)) m.tmp.data()[j++] = std::fabs(d1 - d0);
      }
    double sig = j ? 1.4826 * static_cast<double>(median(m.tmp.data(), j)) / 2.0 : 0.0;
    sig = std::max(sig, 0.5);
    p_.gate = 6.0 * sig;  // T − T_ref holds the noise of both: 6σ/√N is a 4.2σ event of noise alone
  }
  const bool gating = frames() > 0 && p_.gate.value_or(0.0) > 0;
  m.consts.gate = gating ? static_cast<float>(*p_.gate) : 0.0f;
  m.consts.flat_open =
      frames() >= 2 && p_.motion_fraction < 1 && updated_fraction_ >= p_.motion_fraction;
  m.consts.flat_r =
      m.consts.r + m.consts.edge * m.consts.s2 * static_cast<float>(p_.flat_structure);
  const bool bounded = in.type == PixelType::f32;  // else the bound is applied after the kernel
  m.consts.out_lo = bounded ? lo - (hi - lo) : -HUGE_VALF;
  m.consts.out_hi = bounded ? hi + (hi - lo) : HUGE_VALF;

  double probe_ka = 0, probe_kb = 0;
  if (m.probe_x >= 0) {
    // K of the probe from the pre-update covariance (as if its gate were open).
    const std::size_t i = static_cast<std::size_t>(m.probe_y) * w + m.probe_x;
    const double t = m.tref.data()[i];
    const double paa = m.paa.data()[i], pab = m.pab.data()[i], pbb = m.pbb.data()[i];
    const double u = paa * t + pab, v = pab * t + pbb, f = t * u + v + m.consts.r;
    probe_ka = m.consts.alpha * u / f;
    probe_kb = m.consts.beta * v / f;
  }

  detail::StagedPlanes planes{
      {m.a.data(), m.b.data(), m.paa.data(), m.pab.data(), m.pbb.data(), w, h},
      m.yref.data(),
      m.tref.data(),
      nullptr};
  detail::StagedConsts c = m.consts;
  // The first frame has no motion to wait for: it teaches the pattern of flat windows with more
  // trust (R scaled), the edge term still protecting structure.
  if (frames() == 0) {
    c.r *= static_cast<float>(p_.first_noise_scale);
    c.edge *= static_cast<float>(p_.first_edge_scale);
  }
  const detail::StagedTotals tot = m.runner->run(src, obs, out, planes, c);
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
  // The output bound [min − range, max + range] of the frame's (finite) samples.
  if (!bounded) {
    lo = tot.y_lo;
    hi = tot.y_hi;
  }
  const float olo = lo - (hi - lo), ohi = hi + (hi - lo);
  if (p_.destripe > 0) {
    m.destriper->apply(out, updated_fraction_, frames() > 0, p_.destripe, p_.destripe_rows,
                       *m.runner, olo, ohi, m.runner->rows(), m.runner->column_partials(),
                       m.runner->bands());
  } else if (!bounded) {
    m.runner->for_bands([&](int y0, int y1, int) noexcept {
      for (int yy = y0; yy < y1; ++yy) {
        float* o = out.row(yy);
        for (int x = 0; x < w; ++x) o[x] = std::min(std::max(o[x], olo), ohi);
      }
    });
  }
}

CorrectorState KalmanRobustCorrector::state() const {
  const auto& m = *impl_;
  return {m.a.view(), m.b.view(), m.paa.view(), m.pab.view(), m.pbb.view()};
}

void KalmanRobustCorrector::learnt_planes(LearntPlanes& planes) {
  auto& m = *impl_;
  for (Frame<float>* f : {&m.a, &m.b, &m.paa, &m.pab, &m.pbb, &m.yref, &m.tref})
    planes.add(f->data());
}

ParamMap KalmanRobustCorrector::effective_params() const {
  return KalmanRobustParams::table().write(p_);
}

void KalmanRobustCorrector::visit_state(StateVisitor& v) {
  detail::visit_staged_method(v, *impl_, p_, updated_fraction_);
}

void KalmanRobustCorrector::state_loaded() { detail::staged_state_loaded(*impl_); }

void KalmanRobustCorrector::warm_start(const Calibration& cal) {
  detail::check_warm_start("kalman-robust", frames(), width_, height_, cal);
  impl_->warm = std::make_unique<Calibration>(Calibration{cal.gain.clone(), cal.offset.clone()});
}

}  // namespace irnuc
