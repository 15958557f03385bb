// The `kalman-dg` method: the paper's filter plus a temporal gate against ghosting, a gain that
// reverts to 1, edge-aware R, a border-symmetric local mean (all O(W·H) via integral images) and
// a motion-gated column/row destriping stage on the output.
#include "irnuc/kalman_dg.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "kalman_kernel.hpp"
#include "kalman_params_common.hpp"
#include "method_def.hpp"

namespace irnuc {

const ParamTable<KalmanDgParams>& KalmanDgParams::table() {
  using P = KalmanDgParams;
  static const ParamTable<P> t = [] {
    const auto gated = [](const P& p) { return !p.gate || *p.gate > 0; };
    ParamTable<P> tab;
    detail::add_kalman_common(tab);  // all of kalman's but `threads`: this method is single-threaded
    tab.add("gate", &P::gate, 0.0, 1e7,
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
    tab.add("border-radius", &P::border_radius, 0.0, 63.0,
          "near the image border the window shrinks symmetrically down to this half-width, "
          "then is clipped; >= mask/2 is the paper's clipped window");
    tab.add("destripe", &P::destripe, 0.0, 1.0,
          "rate lambda of the destriping stage: a recursive average of the output's "
          "column (and row) means minus their 9-tap moving average, updated with weight "
          "lambda * (updated fraction) so only a moving scene teaches it; 0 disables");
    tab.flag("destripe-rows", &P::destripe_rows,
           "1: the destriping stage also removes row stripes; 0: columns only")
        .used_if([](const P& p) { return p.destripe > 0; }, "when destripe = 0");
    return tab;
  }();
  return t;
}

namespace detail {
MethodInfo kalman_dg_method() {
  return define_method<KalmanDgParams, KalmanDgCorrector>(
      "kalman-dg",
      "the paper's Kalman filter with de-ghosting: temporal update gate, gain reverting to 1, "
      "edge-aware noise, border-symmetric local mean",
      "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-dg");
}
}  // namespace detail

struct KalmanDgCorrector::Impl {
  Frame<float> a, b, paa, pab, pbb, yref, tref;  // yref/tref: Y and T at the last update
  Frame<float> y;    // the current frame as float (non-finite samples replaced)
  Frame<float> tmp;  // scratch for the medians of the first two frames
  std::vector<double> si, sq;  // integral images of Y and Y², (W+1)×(H+1)
  std::vector<int> x0, x1, y0, y1;      // window bounds per column / row (kalman-dg windows)
  std::vector<float> ix, iy;            // 1/sqrt(window width), 1/sqrt(window height)
  std::vector<int> cx0, cx1, cy0, cy1;  // the paper's clipped bounds, for the auto rules
  float alpha = 0, beta = 0, r = 0, qa = 0, qb = 0, gate = 0, edge = 0, s2 = 0;
  // Destriping stage: column/row offsets S, this frame's line means, a prefix-sum scratch.
  std::vector<double> scol, srow, mcol, mrow, pre;
  bool initialised = false;
  std::size_t probe = static_cast<std::size_t>(-1);
};

namespace {

// Window bounds [lo, hi] for every position of a line of n pixels: symmetric around the pixel
// while it is at least `keep` from the border, so a linear scene gradient leaves T unbiased.
void window_bounds(int n, int r, int keep, std::vector<int>& lo, std::vector<int>& hi) {
  lo.resize(static_cast<std::size_t>(n));
  hi.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int d = std::min(i, n - 1 - i);
    const int h = std::min(r, std::max(d, keep));
    lo[static_cast<std::size_t>(i)] = std::max(0, i - h);
    hi[static_cast<std::size_t>(i)] = std::min(n - 1, i + h);
  }
}

template <class T>
void load_t(ConstView<T> in, float* y, const float* yref, int w, int h) noexcept {
  for (int yy = 0; yy < h; ++yy) {
    const T* row = in.row(yy);
    float* o = y + static_cast<std::size_t>(yy) * w;
    const float* ref = yref + static_cast<std::size_t>(yy) * w;
    for (int x = 0; x < w; ++x) {
      const float v = static_cast<float>(row[x]);
      // A NaN/Inf sample (f32 input) would poison every window sum through the integral image:
      // the pixel's last accepted value stands in for it.
      o[x] = std::isfinite(v) ? v : ref[x];
    }
  }
}

// One destriping step on a line profile: S ← S + rate·HP(M − S), HP(v)_i = v_i − mean of v over
// [i−4, i+4] clipped to the line (the column-noise metric's detrending), then S is made zero-mean
// so the stage never shifts the global level. pre has n + 1 entries.
void destripe_step(std::vector<double>& s, std::vector<double>& mv, std::vector<double>& pre,
                   double rate) noexcept {
  const int n = static_cast<int>(s.size());
  pre[0] = 0;
  for (int i = 0; i < n; ++i) {
    mv[i] -= s[i];
    pre[i + 1] = pre[i] + mv[i];
  }
  double mean = 0;
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - 4), hi = std::min(n - 1, i + 4);
    s[i] += rate * (mv[i] - (pre[hi + 1] - pre[lo]) / (hi - lo + 1));
    mean += s[i];
  }
  mean /= n;
  for (int i = 0; i < n; ++i) s[i] -= mean;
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
  const std::size_t n1 = static_cast<std::size_t>(width + 1) * (height + 1);
  m.si.assign(n1, 0.0);
  if (p_.edge_weight > 0) m.sq.assign(n1, 0.0);
  const int r = p_.mask / 2;
  window_bounds(width, r, p_.border_radius, m.x0, m.x1);
  window_bounds(height, r, p_.border_radius, m.y0, m.y1);
  for (auto [lo, hi, inv] : {std::tuple{&m.x0, &m.x1, &m.ix}, std::tuple{&m.y0, &m.y1, &m.iy}})
    for (std::size_t i = 0; i < lo->size(); ++i)
      inv->push_back(1.0f / std::sqrt(static_cast<float>((*hi)[i] - (*lo)[i] + 1)));
  m.scol.assign(static_cast<std::size_t>(width), 0.0);
  m.srow.assign(static_cast<std::size_t>(height), 0.0);
  m.mcol.assign(static_cast<std::size_t>(width), 0.0);
  m.mrow.assign(static_cast<std::size_t>(height), 0.0);
  m.pre.assign(static_cast<std::size_t>(std::max(width, height)) + 1, 0.0);
  window_bounds(width, r, r, m.cx0, m.cx1);
  window_bounds(height, r, r, m.cy0, m.cy1);
  if (p_.probe_x >= 0 || p_.probe_y >= 0) {
    if (p_.probe_x < 0 || p_.probe_x >= width || p_.probe_y < 0 || p_.probe_y >= height)
      throw InvalidArgument("kalman-dg: probe pixel (" + std::to_string(p_.probe_x) + "," +
                            std::to_string(p_.probe_y) + ") is outside the " +
                            std::to_string(width) + "x" + std::to_string(height) + " frame");
    m.probe = static_cast<std::size_t>(p_.probe_y) * width + p_.probe_x;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  diag_ = {nan, nan, nan, nan, nan, nan, nan, nan};
}

KalmanDgCorrector::~KalmanDgCorrector() = default;

void KalmanDgCorrector::step(AnyConstView in, FrameView<float> out) {
  auto& m = *impl_;
  const int w = width_, h = height_;
  const std::size_t npx = m.a.pixels();
  switch (in.type) {
    case PixelType::u8: load_t(in.as<std::uint8_t>(), m.y.data(), m.yref.data(), w, h); break;
    case PixelType::u16: load_t(in.as<std::uint16_t>(), m.y.data(), m.yref.data(), w, h); break;
    case PixelType::f32: load_t(in.as<float>(), m.y.data(), m.yref.data(), w, h); break;
  }
  // Integral images: any window sum is four look-ups, so T costs O(1) per pixel for any mask
  // and any (border-dependent) window shape. Sums of u16 samples and squares stay below 2^53,
  // hence exact in double.
  const std::size_t w1 = static_cast<std::size_t>(w) + 1;
  const bool edge = !m.sq.empty();
  for (int yy = 0; yy < h; ++yy) {
    const float* row = m.y.data() + static_cast<std::size_t>(yy) * w;
    const double* up = m.si.data() + static_cast<std::size_t>(yy) * w1;
    double* cur = m.si.data() + static_cast<std::size_t>(yy + 1) * w1;
    double acc = 0;
    for (int x = 0; x < w; ++x) {
      acc += row[x];
      cur[x + 1] = up[x + 1] + acc;
    }
    if (edge) {
      const double* up2 = m.sq.data() + static_cast<std::size_t>(yy) * w1;
      double* cur2 = m.sq.data() + static_cast<std::size_t>(yy + 1) * w1;
      double acc2 = 0;
      for (int x = 0; x < w; ++x) {
        acc2 += static_cast<double>(row[x]) * row[x];
        cur2[x + 1] = up2[x + 1] + acc2;
      }
    }
  }
  auto box = [&](const std::vector<double>& s, int xa, int xb, int ya, int yb) noexcept {
    const double* top = s.data() + static_cast<std::size_t>(ya) * w1;
    const double* bot = s.data() + static_cast<std::size_t>(yb + 1) * w1;
    return bot[xb + 1] - bot[xa] - top[xb + 1] + top[xa];
  };

  if (!m.initialised) {
    // The kalman auto rules, on the paper's clipped window: s = 1.4826·MAD(Y − T) of frame 0.
    double tsum = 0;
    std::size_t i = 0;
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x < w; ++x, ++i) {
        const int xa = m.cx0[x], xb = m.cx1[x], ya = m.cy0[yy], yb = m.cy1[yy];
        const double cnt = static_cast<double>(xb - xa + 1) * (yb - ya + 1);
        const float t = static_cast<float>(box(m.si, xa, xb, ya, yb) / cnt);
        m.tmp.data()[i] = m.y.data()[i] - t;
        tsum += t;
      }
    const double mean_t = tsum / static_cast<double>(npx);
    const float med = median(m.tmp.data(), npx);
    for (std::size_t j = 0; j < npx; ++j) m.tmp.data()[j] = std::fabs(m.tmp.data()[j] - med);
    double s = 1.4826 * static_cast<double>(median(m.tmp.data(), npx));
    if (!(s > 0.5)) s = 0.5;  // a uniform frame carries no scale: one quantisation step
    const double sa = p_.gain_sigma.value_or(std::clamp(s / std::max(std::fabs(mean_t), 1.0), 1e-3, 1.0));
    const double sb = p_.bias_sigma.value_or(s);
    const double r = p_.noise_var.value_or(s * s);
    p_.gain_sigma = sa;
    p_.bias_sigma = sb;
    p_.noise_var = r;
    if (!p_.q_gain) p_.q_gain = (1.0 - p_.alpha * p_.alpha) * sa * sa;
    if (!p_.q_bias) p_.q_bias = (1.0 - p_.beta * p_.beta) * sb * sb;
    std::fill(m.a.data(), m.a.data() + npx, 1.0f);
    std::fill(m.b.data(), m.b.data() + npx, 0.0f);
    std::fill(m.paa.data(), m.paa.data() + npx, static_cast<float>(sa * sa));
    std::fill(m.pab.data(), m.pab.data() + npx, 0.0f);
    std::fill(m.pbb.data(), m.pbb.data() + npx, static_cast<float>(sb * sb));
    m.alpha = static_cast<float>(p_.alpha);
    m.beta = static_cast<float>(p_.beta);
    m.r = static_cast<float>(r);
    m.qa = static_cast<float>(*p_.q_gain);
    m.qb = static_cast<float>(*p_.q_bias);
    m.edge = static_cast<float>(p_.edge_weight);
    m.s2 = static_cast<float>(s * s);
    m.initialised = true;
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
    p_.gate = 4.0 * sig;  // noise alone opens a 4σ gate on 0.5% of pixel-frames
  }
  // Frame 0 always updates (the gate has no reference yet); frame 1 needs the derived gate.
  const bool gating = frames() > 0 && p_.gate.value_or(0.0) > 0;
  const float g = static_cast<float>(p_.gate.value_or(0.0));
  m.gate = g;

  const float alpha = m.alpha, beta = m.beta, rr = m.r, qa = m.qa, qb = m.qb;
  const float a2 = alpha * alpha, b2 = beta * beta, ab = alpha * beta;
  const float a_off = p_.mean_revert ? 1.0f - alpha : 0.0f;  // A ← αA + (1 − α) reverts to 1
  const bool predict = p_.gate_predict;
  const bool on_mean = p_.gate_on_mean;
  double sp_a = 0, sp_b = 0, sk_a = 0, sk_b = 0;
  std::size_t updated = 0;
  double probe_ka = 0, probe_kb = 0;
  for (int yy = 0; yy < h; ++yy) {
    const std::size_t base = static_cast<std::size_t>(yy) * w;
    const float* Y = m.y.data() + base;
    float* Yr = m.yref.data() + base;
    float* Tr = m.tref.data() + base;
    float* A = m.a.data() + base;
    float* B = m.b.data() + base;
    float* Paa = m.paa.data() + base;
    float* Pab = m.pab.data() + base;
    float* Pbb = m.pbb.data() + base;
    float* orow = out.row(yy);
    const int ya = m.y0[yy], yb = m.y1[yy];
    const float giy = m.iy[yy];
    double rp_a = 0, rp_b = 0, rk_a = 0, rk_b = 0;
    for (int x = 0; x < w; ++x) {
      const float yv = Y[x];
      const int xa = m.x0[x], xb = m.x1[x];
      const double cnt = static_cast<double>(xb - xa + 1) * (yb - ya + 1);
      const double sum = box(m.si, xa, xb, ya, yb);
      const float t = static_cast<float>(sum / cnt);
      // On T the gate is scaled to T's own noise, σ/√(window pixels), so clipped border windows
      // (fewer pixels, noisier T) are not opened by noise more often than interior ones.
      const bool open =
          !gating || (on_mean ? std::fabs(t - Tr[x]) > g * m.ix[x] * giy : std::fabs(yv - Yr[x]) > g);
      if (open) {
        float r = rr;
        if (edge) {
          // Scene structure inside the window is error of T as an irradiance estimate: it
          // enters as observation noise on top of the nonuniformity's own spread s².
          const double mt = sum / cnt;
          const double var = box(m.sq, xa, xb, ya, yb) / cnt - mt * mt;
          const double excess = var - static_cast<double>(m.s2);
          if (excess > 0) r = static_cast<float>(rr + m.edge * excess);
        }
        const float paa = Paa[x], pab = Pab[x], pbb = Pbb[x];
        const float u = paa * t + pab;
        const float v = pab * t + pbb;
        const float f = std::max(t * u + v + r, r);
        const float inv_f = 1.0f / f;
        const float e = yv - (A[x] * t + B[x]);
        const float ka = alpha * u * inv_f;
        const float kb = beta * v * inv_f;
        const float an = alpha * A[x] + a_off + ka * e;
        const float bn = beta * B[x] + kb * e;
        // The stable covariance update of the kalman kernel: (R·P + det(P)·n nᵀ)/F, n = [1, −T].
        const float det = std::max(paa * pbb - pab * pab, 0.0f);
        Paa[x] = a2 * ((det + r * paa) * inv_f) + qa;
        Pab[x] = ab * ((r * pab - t * det) * inv_f);
        Pbb[x] = b2 * ((t * t * det + r * pbb) * inv_f) + qb;
        // A gain driven through zero by a dead pixel would make the next innovation explode;
        // the output clamps it anyway, so the state is kept finite and positive too.
        A[x] = std::isfinite(an) ? std::max(an, detail::kMinGain) : A[x];
        B[x] = std::isfinite(bn) ? bn : B[x];
        Yr[x] = yv;
        Tr[x] = t;
        rk_a += ka;
        rk_b += kb;
        ++updated;
        if (base + static_cast<std::size_t>(x) == m.probe) {
          probe_ka = ka;
          probe_kb = kb;
        }
      } else if (predict) {
        A[x] = alpha * A[x] + a_off;
        B[x] = beta * B[x];
        Paa[x] = a2 * Paa[x] + qa;
        Pab[x] = ab * Pab[x];
        Pbb[x] = b2 * Pbb[x] + qb;
      }
      orow[x] = (yv - B[x]) / std::max(A[x], detail::kMinGain);
      rp_a += Paa[x];
      rp_b += Pbb[x];
    }
    sp_a += rp_a;
    sp_b += rp_b;
    sk_a += rk_a;
    sk_b += rk_b;
  }
  const double n = static_cast<double>(npx);
  diag_.mean_p_gain = sp_a / n;
  diag_.mean_p_bias = sp_b / n;
  diag_.mean_k_gain = sk_a / n;
  diag_.mean_k_bias = sk_b / n;
  if (m.probe != static_cast<std::size_t>(-1)) {
    diag_.probe_p_gain = m.paa.data()[m.probe];
    diag_.probe_p_bias = m.pbb.data()[m.probe];
    diag_.probe_k_gain = probe_ka;
    diag_.probe_k_bias = probe_kb;
  }
  updated_fraction_ = static_cast<double>(updated) / n;
  if (p_.destripe > 0) destripe(out);
}

void KalmanDgCorrector::destripe(FrameView<float> out) noexcept {
  // The stage learns from frames where the gate let pixels through, i.e. the scene moved: scene
  // columns then pass over different sensor columns and average out of S, while the fixed
  // column pattern does not. Frame 0 (always "updated") teaches nothing.
  auto& m = *impl_;
  const int w = width_, h = height_;
  const bool rows = p_.destripe_rows;
  const double f = frames() > 0 ? updated_fraction_ : 0.0;
  if (f > 0.05) {
    std::fill(m.mcol.begin(), m.mcol.end(), 0.0);
    for (int yy = 0; yy < h; ++yy) {
      const float* o = out.row(yy);
      double rs = 0;
      for (int x = 0; x < w; ++x) {
        const double v = std::isfinite(o[x]) ? static_cast<double>(o[x]) : 0.0;
        m.mcol[static_cast<std::size_t>(x)] += v;
        rs += v;
      }
      m.mrow[static_cast<std::size_t>(yy)] = rs / w;
    }
    for (double& c : m.mcol) c /= h;
    // A recursive mean whose step is weighted by the motion seen in this frame. Noise alone
    // opens the gate on a few per cent of the pixels of a still scene (at most 5%, see the
    // StillSceneStopsLearning test): that share counts as no motion.
    const double rate = p_.destripe * std::clamp((f - 0.05) / 0.95, 0.0, 1.0);
    destripe_step(m.scol, m.mcol, m.pre, rate);
    if (rows) destripe_step(m.srow, m.mrow, m.pre, rate);
  }
  for (int yy = 0; yy < h; ++yy) {
    float* o = out.row(yy);
    const float sr = rows ? static_cast<float>(m.srow[static_cast<std::size_t>(yy)]) : 0.0f;
    for (int x = 0; x < w; ++x) o[x] -= static_cast<float>(m.scol[static_cast<std::size_t>(x)]) + sr;
  }
}

CorrectorState KalmanDgCorrector::state() const {
  const auto& m = *impl_;
  return {m.a.view(), m.b.view(), m.paa.view(), m.pab.view(), m.pbb.view()};
}

ParamMap KalmanDgCorrector::effective_params() const { return KalmanDgParams::table().write(p_); }

}  // namespace irnuc
