// SPDX-License-Identifier: Apache-2.0
// The `kalman` method: parameters, data-derived defaults and the corrector around the kernel.
#include "irnuc/kalman.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "irnuc/boxmean.hpp"
#include "irnuc/error.hpp"
#include "kalman_kernel.hpp"
#include "kalman_params_common.hpp"
#include "kalman_state.hpp"
#include "method_def.hpp"
#include "thread_pool.hpp"

namespace irnuc {

const ParamTable<KalmanParams>& KalmanParams::table() {
  static const ParamTable<KalmanParams> t = [] {
    ParamTable<KalmanParams> tab;
    detail::add_kalman_common(tab);
    tab.add("threads", &KalmanParams::threads, 0, 256,
            "worker threads; 0 uses every hardware thread")
        .shared();
    return tab;
  }();
  return t;
}

namespace detail {
MethodInfo kalman_method() {
  MethodInfo m = define_method<KalmanParams, KalmanCorrector>(
      "kalman", "per-pixel Kalman filter of gain and bias with a local-mean irradiance (the paper)",
      "S. K. Sobarzo, S. N. Torres, Real-Time Kalman Filtering for Nonuniformity Correction on "
      "Infrared Image Sequences: Performance and Analysis, CIARP 2005, LNCS 3773, eqs 1-7");
  // T is the mean of the raw input over the (clipped) window: with the derived parameters
  // fixed, an output pixel depends on the input within mask/2 pixels only.
  m.halo = [](const ParamMap& p) { return static_cast<int>(p.at("mask")) / 2; };
  return m;
}
}  // namespace detail

KalmanAuto kalman_auto_params(AnyConstView frame, int mask) {
  const int w = frame.width, h = frame.height;
  Frame<float> t(w, h);
  box_mean(frame, t.view(), mask / 2);
  Frame<float> y(w, h);
  to_float(frame, y.view());
  std::vector<float> d(y.pixels());
  double tsum = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i] = y.data()[i] - t.data()[i];
    tsum += t.data()[i];
  }
  const double mean_t = tsum / static_cast<double>(d.size());
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  const float med = *mid;
  for (float& v : d) v = std::fabs(v - med);
  std::nth_element(d.begin(), mid, d.end());
  double s = 1.4826 * static_cast<double>(*mid);
  // A perfectly uniform first frame (shutter, or synthetic) carries no scale: fall back to one
  // quantisation step so the filter still starts.
  if (!(s > 0.5)) s = 0.5;
  KalmanAuto a;
  a.bias_sigma = s;
  a.gain_sigma = std::clamp(s / std::max(std::fabs(mean_t), 1.0), 1e-3, 1.0);
  a.noise_var = s * s;
  return a;
}

struct KalmanCorrector::Impl {
  Frame<float> a, b, paa, pab, pbb;
  std::vector<detail::KalmanWorkspace> ws;      // one per participant of the pool
  std::vector<detail::KalmanRowSums> row_sums;  // per row: the diagnostics reduce in row order
  std::unique_ptr<detail::ThreadPool> pool;     // null when running on the caller's thread only
  int bands = 1;
  detail::KalmanConsts consts{};
  bool initialised = false;
  int probe_x = -1, probe_y = -1;
  std::unique_ptr<Calibration> warm;  // applied on the first frame
};

KalmanCorrector::KalmanCorrector(int width, int height, const KalmanParams& params)
    : Corrector(width, height), p_(params), impl_(std::make_unique<Impl>()) {
  KalmanParams::table().validate("kalman", p_);
  auto& m = *impl_;
  m.a = Frame<float>(width, height);
  m.b = Frame<float>(width, height);
  m.paa = Frame<float>(width, height);
  m.pab = Frame<float>(width, height);
  m.pbb = Frame<float>(width, height);
  const int threads = p_.threads > 0
                          ? p_.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // A few bands per thread let the dynamic hand-out absorb other load on the machine; bands
  // shorter than the window would spend more on their halo (2r rows of column sums) than on work.
  const int min_rows = std::max(16, p_.mask);
  m.bands = threads == 1 ? 1 : std::clamp(height / min_rows, threads, 4 * threads);
  for (int i = 0; i < threads; ++i) m.ws.emplace_back(width, p_.mask / 2);
  m.row_sums.assign(static_cast<std::size_t>(height), {});
  if (threads > 1) m.pool = std::make_unique<detail::ThreadPool>(threads);
  if (detail::check_probe("kalman", p_.probe_x, p_.probe_y, width, height)) {
    m.probe_x = p_.probe_x;
    m.probe_y = p_.probe_y;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  diag_ = {nan, nan, nan, nan, nan, nan, nan, nan};
}

KalmanCorrector::~KalmanCorrector() = default;

void KalmanCorrector::step(AnyConstView in, FrameView<float> out) {
  auto& m = *impl_;
  if (!m.initialised) {
    // Derived defaults come from the first frame; the filter starts at x0 = [1, 0].
    KalmanAuto au{};
    if (!p_.gain_sigma || !p_.bias_sigma || !p_.noise_var) au = kalman_auto_params(in, p_.mask);
    const double sa = p_.gain_sigma.value_or(au.gain_sigma);
    const double sb = p_.bias_sigma.value_or(au.bias_sigma);
    const double r = p_.noise_var.value_or(au.noise_var);
    p_.gain_sigma = sa;
    p_.bias_sigma = sb;
    p_.noise_var = r;
    if (!p_.q_gain) p_.q_gain = (1.0 - p_.alpha * p_.alpha) * sa * sa;
    if (!p_.q_bias) p_.q_bias = (1.0 - p_.beta * p_.beta) * sb * sb;
    const std::size_t n = m.a.pixels();
    std::fill(m.a.data(), m.a.data() + n, 1.0f);
    std::fill(m.b.data(), m.b.data() + n, 0.0f);
    std::fill(m.paa.data(), m.paa.data() + n, static_cast<float>(sa * sa));
    std::fill(m.pab.data(), m.pab.data() + n, 0.0f);
    std::fill(m.pbb.data(), m.pbb.data() + n, static_cast<float>(sb * sb));
    m.consts = {static_cast<float>(p_.alpha),   static_cast<float>(p_.beta),
                static_cast<float>(r),          static_cast<float>(*p_.q_gain),
                static_cast<float>(*p_.q_bias), p_.mask / 2};
    m.initialised = true;
    if (m.warm)
      detail::apply_warm_start(*m.warm, m.a.data(), m.b.data(), m.paa.data(), m.pbb.data(), n);
  }
  // Probe gains need the pre-update covariance: computed from it before the kernel runs.
  double probe_ka = std::numeric_limits<double>::quiet_NaN(), probe_kb = probe_ka;
  if (m.probe_x >= 0) {
    // The local mean at the probe is recomputed directly: one window, O(mask²).
    const int r = m.consts.radius, px = m.probe_x, py = m.probe_y;
    double sum = 0;
    int cnt = 0;
    for (int yy = std::max(0, py - r); yy <= std::min(height_ - 1, py + r); ++yy)
      for (int xx = std::max(0, px - r); xx <= std::min(width_ - 1, px + r); ++xx, ++cnt) {
        switch (in.type) {
          case PixelType::u8: sum += in.as<std::uint8_t>()(xx, yy); break;
          case PixelType::u16: sum += in.as<std::uint16_t>()(xx, yy); break;
          case PixelType::f32: sum += in.as<float>()(xx, yy); break;
        }
      }
    const double t = static_cast<float>(sum / cnt);
    const double paa = m.paa(px, py), pab = m.pab(px, py), pbb = m.pbb(px, py);
    const double u = paa * t + pab, v = pab * t + pbb, f = t * u + v + m.consts.r;
    probe_ka = m.consts.alpha * u / f;
    probe_kb = m.consts.beta * v / f;
  }
  detail::KalmanPlanes planes{m.a.data(),   m.b.data(), m.paa.data(), m.pab.data(),
                              m.pbb.data(), width_,     height_};
  detail::KalmanRowSums* rs = m.row_sums.data();
  if (!m.pool) {
    detail::kalman_band(in, out, planes, m.consts, 0, height_, m.ws[0], rs);
  } else {
    const int h = height_, nb = m.bands;
    auto band = [&](int b, int who) noexcept {
      const int y0 = static_cast<int>(static_cast<long long>(b) * h / nb);
      const int y1 = static_cast<int>(static_cast<long long>(b + 1) * h / nb);
      detail::kalman_band(in, out, planes, m.consts, y0, y1, m.ws[static_cast<std::size_t>(who)],
                          rs);
    };
    m.pool->run(nb, band);
  }
  detail::KalmanRowSums sums;
  for (int y = 0; y < height_; ++y) {
    sums.p_a += rs[y].p_a;
    sums.p_b += rs[y].p_b;
    sums.k_a += rs[y].k_a;
    sums.k_b += rs[y].k_b;
  }
  const double n = static_cast<double>(width_) * height_;
  diag_.mean_p_gain = sums.p_a / n;
  diag_.mean_p_bias = sums.p_b / n;
  diag_.mean_k_gain = sums.k_a / n;
  diag_.mean_k_bias = sums.k_b / n;
  if (m.probe_x >= 0) {
    diag_.probe_p_gain = m.paa(m.probe_x, m.probe_y);
    diag_.probe_p_bias = m.pbb(m.probe_x, m.probe_y);
    diag_.probe_k_gain = probe_ka;
    diag_.probe_k_bias = probe_kb;
  }
}

CorrectorState KalmanCorrector::state() const {
  const auto& m = *impl_;
  return {m.a.view(), m.b.view(), m.paa.view(), m.pab.view(), m.pbb.view()};
}

void KalmanCorrector::learnt_planes(LearntPlanes& planes) {
  auto& m = *impl_;
  for (Frame<float>* f : {&m.a, &m.b, &m.paa, &m.pab, &m.pbb}) planes.add(f->data());
}

ParamMap KalmanCorrector::effective_params() const { return KalmanParams::table().write(p_); }

void KalmanCorrector::visit_state(StateVisitor& v) {
  auto& m = *impl_;
  v.scalar("initialised", m.initialised);
  detail::visit_kalman_auto(v, p_);
  detail::visit_kalman_planes(v, m.a, m.b, m.paa, m.pab, m.pbb);
  v.scalar("c-alpha", m.consts.alpha);
  v.scalar("c-beta", m.consts.beta);
  v.scalar("c-r", m.consts.r);
  v.scalar("c-q-gain", m.consts.q_a);
  v.scalar("c-q-bias", m.consts.q_b);
  v.scalar("c-radius", m.consts.radius);
}

// The window radius sizes the kernel's workspaces (built from the trusted mask at
// construction): it is derived again, never taken from the file.
void KalmanCorrector::state_loaded() { impl_->consts.radius = p_.mask / 2; }

void KalmanCorrector::warm_start(const Calibration& cal) {
  detail::check_warm_start("kalman", frames(), width_, height_, cal);
  impl_->warm = std::make_unique<Calibration>(Calibration{cal.gain.clone(), cal.offset.clone()});
}

}  // namespace irnuc
