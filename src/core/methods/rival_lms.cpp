// SPDX-License-Identifier: Apache-2.0
// The `lms` and `gated-lms` methods: Scribner's LMS NUC on normalised data, with Torres'
// adaptive learning rate and Hardie's Gaussian desired image and update gate as options.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "engine/rival_filters.hpp"
#include "framework/state_bounds.hpp"
#include "irnuc/error.hpp"
#include "irnuc/rivals.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

// ----------------------------------------------------------------------------- parameter tables

namespace {

// The adaptive-rate and data-scale parameters both LMS variants take.
template <class P>
void add_adaptive(ParamTable<P>& t) {
  const auto adaptive = [](const P& p) { return p.adaptive; };
  t.flag("adaptive", &P::adaptive,
         "Torres et al. (2003) adaptive learning rate: the rate at each pixel is divided by "
         "1 + sigma^2/V, sigma^2 the local spatial variance of the raw frame, so edges (where the "
         "desired image is least trustworthy) learn slowly");
  t.add("var-mask", &P::var_mask, 3, 127,
        "window side in pixels of the local variance sigma^2 of the adaptive rate")
      .odd()
      .used_if(adaptive, "unless adaptive = 1");
  t.add("var-ref", &P::var_ref, 1e-12, 1e14,
        "V (DN^2): the local variance at which the adaptive rate is halved; V = 1 is the "
        "published form rate/(1 + sigma^2) with sigma in DN",
        "median over pixels of the first frame's local variance, at least (0.001 S)^2")
      .used_if(adaptive, "unless adaptive = 1");
  t.add("scale", &P::scale, 1e-12, 1e12,
        "S (DN): data scale; the LMS runs on Y/S and X/S, which makes the rate independent of "
        "the bit depth",
        "mean |Y| of the first frame (1 if that is 0)");
}

}  // namespace

const ParamTable<LmsParams>& LmsParams::table() {
  using P = LmsParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> tab;
    tab.add("rate", &P::rate, 1e-9, 0.5,
            "learning rate eta of G <- G - 2 eta e Y/S, O <- O - 2 eta e (dimensionless, on "
            "normalised data); larger converges faster but ghosts and burns in more");
    tab.flag("four-neighbor", &P::four_neighbor,
             "desired image = mean of the 4 nearest neighbours of the corrected frame (Scribner); "
             "0 uses the box mean over 'mask'");
    tab.add("mask", &P::mask, 3, 127,
            "box-mean window side in pixels of the desired image when four-neighbor = 0 (the "
            "window includes the pixel itself)")
        .odd()
        .used_if([](const P& p) { return !p.four_neighbor; }, "unless four-neighbor = 0");
    add_adaptive(tab);
    return tab;
  }();
  return t;
}

const ParamTable<GatedLmsParams>& GatedLmsParams::table() {
  using P = GatedLmsParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> tab;
    tab.add("rate", &P::rate, 1e-9, 0.5,
            "step K of the gated LMS updates G <- G - 2 K e Y/S, O <- O - 2 K e (dimensionless, on "
            "normalised data; Hardie et al.'s 0.05)");
    tab.add("sigma", &P::sigma, 0.1, 50.0,
            "standard deviation in pixels of the Gaussian low-pass that forms the desired image "
            "(Hardie et al.: 5)");
    tab.add("mask", &P::mask, 3, 127,
            "support side in pixels of the Gaussian filter (Hardie et al.: 21)")
        .odd();
    tab.add(
        "threshold", &P::threshold, 0.0, 1e12,
        "gate T (DN): a pixel is updated only when its desired-image value has changed by more "
        "than T since the reference (the last update, or the previous frame); halts learning "
        "where the scene does not move, which is what suppresses ghosting",
        "0.5 * 1.4826 * MAD over pixels of the first frame's desired image (DN): half its robust "
        "spatial spread");
    tab.flag(
        "gate-since-update", &P::gate_since_update,
        "1: the gate compares with the desired value at the pixel's last update (Hardie et al.); "
        "0: with the previous frame's desired value");
    add_adaptive(tab);
    return tab;
  }();
  return t;
}

// ----------------------------------------------------------------------------- the engine

namespace detail {

enum class Desired { four_neighbor, box, gaussian };

/// Everything that distinguishes `lms` from `gated-lms`.
struct LmsConfig {
  double rate = 0.01;
  Desired desired = Desired::four_neighbor;
  int radius = 1;  // box or Gaussian half window
  double sigma = 5;
  bool adaptive = false;
  int var_radius = 1;
  std::optional<double> var_ref, scale;
  bool gated = false;
  std::optional<double> threshold;
  bool gate_since_update = true;
};

// Smallest correction gain used when converting to the sensor model (A = 1/G): keeps the state
// finite should a pathological pixel drive G to or below zero.
inline constexpr float kMinCorrGain = 1e-3f;

struct LmsEngine {
  LmsConfig c;
  int w, h;
  Frame<float> g, o;        // correction X/S = g·Y/S + o (o in units of S)
  Frame<float> xt, d, tmp;  // corrected frame /S, desired image /S, Gaussian scratch
  Frame<float> eta;         // per-pixel rate (adaptive), also first-frame variance scratch
  Frame<float> z;           // gate reference: desired value /S at the reference time
  Frame<float> gain, bias;  // sensor-model state A = 1/g, B = −S·o/g
  std::vector<double> colsum, colsq;
  std::vector<float> taps;
  std::vector<float> scratch;  // first-frame medians (allocated only if something is "auto")
  double S = 1, V = 1, T = 0;
  bool initialised = false;
  double updated_fraction = std::numeric_limits<double>::quiet_NaN();

  LmsEngine(int width, int height, const LmsConfig& cfg);
  void process(AnyConstView in, FrameView<float> out);
  void initialise(AnyConstView in);
};

LmsEngine::LmsEngine(int width, int height, const LmsConfig& cfg) : c(cfg), w(width), h(height) {
  g = Frame<float>(w, h);
  o = Frame<float>(w, h);
  std::fill(g.data(), g.data() + g.pixels(), 1.0f);
  xt = Frame<float>(w, h);
  d = Frame<float>(w, h);
  if (c.desired == Desired::gaussian) {
    tmp = Frame<float>(w, h);
    taps = gaussian_taps(c.sigma, c.radius);
  }
  if (c.adaptive) eta = Frame<float>(w, h);
  if (c.gated) z = Frame<float>(w, h);
  gain = Frame<float>(w, h);
  bias = Frame<float>(w, h);
  std::fill(gain.data(), gain.data() + gain.pixels(), 1.0f);
  colsum.assign(static_cast<std::size_t>(w), 0.0);
  colsq.assign(static_cast<std::size_t>(w), 0.0);
  if ((c.adaptive && !c.var_ref) || (c.gated && !c.threshold))
    scratch.assign(static_cast<std::size_t>(w) * h, 0.0f);
}

namespace {

template <class T>
double mean_abs(ConstView<T> in) noexcept {
  double s = 0;
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    for (int x = 0; x < in.width; ++x) s += std::fabs(static_cast<double>(row[x]));
  }
  return s / (static_cast<double>(in.width) * in.height);
}

// X/S = g·Y/S + o for every pixel; out = S·(X/S).
template <class T>
void lms_predict(ConstView<T> in, float inv_s, float s, const float* g, const float* o, float* xt,
                 FrameView<float> out) noexcept {
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    const std::ptrdiff_t base = static_cast<std::ptrdiff_t>(y) * in.width;
    float* orow = out.row(y);
    for (int x = 0; x < in.width; ++x) {
      const float v = g[base + x] * (static_cast<float>(row[x]) * inv_s) + o[base + x];
      xt[base + x] = v;
      orow[x] = v * s;
    }
  }
}

struct UpdateArgs {
  const float* xt;
  const float* d;
  const float* eta;  // per-pixel rate, or null for the constant `rate`
  float rate;
  float* g;
  float* o;
  float* z;    // gate reference, or null when ungated
  float thr;   // gate threshold in units of S
  bool first;  // the gate is open on the first frame (no reference yet)
  bool since_update;
  float s;
  float* gain;
  float* bias;
};

// e = X/S − D/S; G ← G − 2η e Y/S, O ← O − 2η e where the gate is open; returns the count
// of updated pixels. η is capped at 1/(2(1 + (Y/S)²)), which keeps the per-pixel error
// contraction 1 − 2η(1 + (Y/S)²) in [0, 1): hot or saturated pixels cannot diverge.
template <class T>
long long lms_update(ConstView<T> in, const UpdateArgs& a) noexcept {
  long long updated = 0;
  const float inv_s = 1.0f / a.s;
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    const std::ptrdiff_t base = static_cast<std::ptrdiff_t>(y) * in.width;
    for (int x = 0; x < in.width; ++x) {
      const std::ptrdiff_t i = base + x;
      bool open = true;
      if (a.z) {
        open = a.first || std::fabs(a.d[i] - a.z[i]) > a.thr;
        if (open || !a.since_update) a.z[i] = a.d[i];
      }
      if (open) {
        const float yt = static_cast<float>(row[x]) * inv_s;
        const float e = a.xt[i] - a.d[i];
        const float cap = 0.5f / (1.0f + yt * yt);
        const float step = std::min(a.eta ? a.eta[i] : a.rate, cap);
        a.g[i] -= 2.0f * step * e * yt;
        a.o[i] -= 2.0f * step * e;
        ++updated;
      }
      const float gg = std::max(a.g[i], kMinCorrGain);
      a.gain[i] = 1.0f / gg;
      a.bias[i] = -a.s * a.o[i] / gg;
    }
  }
  return updated;
}

}  // namespace

void LmsEngine::initialise(AnyConstView in) {
  // The correction starts at the identity whatever a loaded state that had not started held
  // (a fresh engine holds it already); the gate reference, the rate and the sensor-model planes
  // are all written by the first frame.
  std::fill(g.data(), g.data() + g.pixels(), 1.0f);
  std::fill(o.data(), o.data() + o.pixels(), 0.0f);
  V = 1;
  T = 0;
  if (c.scale) {
    S = *c.scale;
  } else {
    S = with_input(in, [](auto v) { return mean_abs(v); });
    if (!(S > 0) || !std::isfinite(S)) S = 1.0;
    c.scale = S;
  }
  if (c.adaptive) {
    if (c.var_ref) {
      V = *c.var_ref;
    } else {
      local_variance(in, eta.data(), c.var_radius, colsum.data(), colsq.data());
      std::copy(eta.data(), eta.data() + eta.pixels(), scratch.data());
      V = std::max(static_cast<double>(median_inplace(scratch.data(), scratch.size())),
                   1e-6 * S * S);
      c.var_ref = V;
    }
  }
}

void LmsEngine::process(AnyConstView in, FrameView<float> out) {
  const bool first = !initialised;
  if (first) {
    initialise(in);
    initialised = true;
  }
  const float s = static_cast<float>(S);
  with_input(in, [&](auto v) { lms_predict(v, 1.0f / s, s, g.data(), o.data(), xt.data(), out); });
  switch (c.desired) {
    case Desired::four_neighbor: four_neighbor_mean(xt.data(), d.data(), w, h); break;
    case Desired::box: box_mean_plane(xt.data(), d.data(), w, h, c.radius, colsum.data()); break;
    case Desired::gaussian:
      gaussian_plane(xt.data(), d.data(), tmp.data(), w, h, taps.data(), c.radius);
      break;
  }
  if (first && c.gated && !c.threshold) {
    // T from the spread of the first desired image: half the scene contrast, so an update
    // needs the scene at that pixel to have changed substantially, which decorrelates
    // successive updates (smaller T converges faster but ghosts more).
    std::copy(d.data(), d.data() + d.pixels(), scratch.data());
    const float med = median_inplace(scratch.data(), scratch.size());
    for (std::size_t i = 0; i < scratch.size(); ++i) scratch[i] = std::fabs(d.data()[i] - med);
    const double mad = median_inplace(scratch.data(), scratch.size());
    T = 0.5 * 1.4826 * mad * S;
    c.threshold = T;
  } else if (first && c.gated) {
    T = *c.threshold;
  }
  if (c.adaptive) {
    local_variance(in, eta.data(), c.var_radius, colsum.data(), colsq.data());
    const float rate = static_cast<float>(c.rate), inv_v = static_cast<float>(1.0 / V);
    float* e = eta.data();
    for (std::size_t i = 0; i < eta.pixels(); ++i) e[i] = rate / (1.0f + e[i] * inv_v);
  }
  UpdateArgs a{xt.data(),
               d.data(),
               c.adaptive ? eta.data() : nullptr,
               static_cast<float>(c.rate),
               g.data(),
               o.data(),
               c.gated ? z.data() : nullptr,
               static_cast<float>(T / S),
               first,
               c.gate_since_update,
               s,
               gain.data(),
               bias.data()};
  const long long n = with_input(in, [&](auto v) { return lms_update(v, a); });
  updated_fraction = static_cast<double>(n) / static_cast<double>(g.pixels());
}

}  // namespace detail

// ----------------------------------------------------------------------------- the methods

namespace detail {
namespace {

// The learnt correction, the gate's reference and the values fixed on the first frame; the
// desired image, the rate plane and the sums are rebuilt every frame.
//
// The correction gain G starts at 1 and may leave (0, ∞) on a pathological pixel (hence the
// floor kMinCorrGain of the sensor model): it is kept within ±10^3, the offset O (in units of
// S) within ±2^36 DN once multiplied by S, the gate reference like a level. The sensor model
// A = 1/max(G, 10^-3) is in (0, 10^3].
struct LmsState {
  std::unique_ptr<LmsEngine> e;
  template <class P>
  void visit(StateVisitor& v, P&) {
    using namespace state_bounds;
    LmsEngine& m = *e;
    v.started("initialised", m.initialised);
    v.scalar("scale", m.c.scale);
    v.scalar("var-ref", m.c.var_ref);
    v.scalar("threshold", m.c.threshold);
    // S, V and T: 1, 1 and 0 until the first frame sets them from the (derived) parameters.
    const bool on = m.initialised;
    v.scalar("s", m.S, Bounds::equal(on ? value_or_nan(m.c.scale) : 1.0, "scale"));
    v.scalar("v", m.V,
             Bounds::equal(on && m.c.adaptive ? value_or_nan(m.c.var_ref) : 1.0, "var-ref"));
    v.scalar("t", m.T,
             Bounds::equal(on && m.c.gated ? value_or_nan(m.c.threshold) : 0.0, "threshold"));
    v.learnt("correction-gain", m.g, Bounds{-1e3, 1e3});
    v.learnt("correction-offset", m.o, Bounds{-kLevel / m.S, kLevel / m.S, false, "2^36 DN / S"});
    if (m.c.gated) v.learnt("gate-reference", m.z, kLevelBounds);
    v.learnt("gain", m.gain, Bounds{0, 1e3, true});
    v.learnt("offset", m.bias, kLevelBounds);
  }
  static double value_or_nan(const std::optional<double>& x) noexcept {
    return x.value_or(std::numeric_limits<double>::quiet_NaN());
  }
};

// What lms and gated-lms share around the engine: P is their parameter struct.
template <class P>
struct LmsCommon {
  using Params = P;
  // The engine's planes: g and o, the corrected and desired frames, gain and bias, plus the
  // Gaussian scratch (gated-lms), the adaptive rate, the gate reference (gated-lms) and the
  // first frame's median scratch of a derived var-ref or threshold. Learnt: g, o, gain, bias
  // and the gate reference.
  static WorkingBytes working_bytes(int w, int h, const Params& p) {
    constexpr bool gated = requires { p.threshold; };
    bool adaptive = false, derive = false;
    if constexpr (requires { p.adaptive; }) adaptive = p.adaptive;
    if constexpr (requires { p.var_ref; }) derive = adaptive && !p.var_ref;
    if constexpr (gated) derive = derive || !p.threshold;
    const std::uint64_t planes = 6u + (gated ? 2u : 0u) + (adaptive ? 1u : 0u) + (derive ? 1u : 0u);
    return {plane_bytes(w, h, planes * sizeof(float)) + 16u * w + 65536u,
            plane_bytes(w, h, (gated ? 5u : 4u) * sizeof(float))};
  }
  using State = LmsState;
  State state;
  LmsConfig config(const P& p) const {
    LmsConfig c;
    c.rate = p.rate;
    c.radius = p.mask / 2;
    c.adaptive = p.adaptive;
    c.var_radius = p.var_mask / 2;
    c.var_ref = p.var_ref;
    c.scale = p.scale;
    return c;
  }
  CorrectorState view() const { return {state.e->gain.view(), state.e->bias.view(), {}, {}, {}}; }
  void effective(const P& p, ParamMap& m) const {
    const LmsEngine& e = *state.e;
    if (e.c.gated && e.c.threshold) m["threshold"] = *e.c.threshold;
    if (e.c.scale) m["scale"] = *e.c.scale;
    if (e.c.var_ref) m["var-ref"] = *e.c.var_ref;
    // V is only meaningful (and only derived) when the adaptive rate is on.
    if (!p.adaptive && !p.var_ref) m.erase("var-ref");
  }
};

struct Lms : LmsCommon<LmsParams> {
  static constexpr MethodMeta meta{
      "lms",
      "Scribner's neural-network LMS: per-pixel gain and offset learned towards the local "
      "spatial mean of the corrected frame (optional Torres adaptive rate)",
      "D. A. Scribner, K. A. Sarkady, M. R. Kruer, J. T. Caulfield, J. D. Hunt, C. Herman, "
      "Adaptive nonuniformity correction for IR focal-plane arrays using neural networks, Proc. "
      "SPIE 1541, pp. 100-109, 1991; D. A. Scribner et al., Adaptive retina-like preprocessing "
      "for imaging detector arrays, IEEE ICNN 1993, vol. 3, pp. 1955-1960; adaptive rate: S. N. "
      "Torres, E. M. Vera, R. A. Reeves, S. K. Sobarzo, Adaptive scene-based nonuniformity "
      "correction method for infrared focal plane arrays, Proc. SPIE 5076, 2003",
      "the desired image is the local mean of the corrected frame, so each frame's error spreads "
      "mask/2 (or 1) pixels further through the learnt state, and the auto data scale S is mean "
      "|Y| of the whole first frame"};
  void init(const MethodSetup<Params>& s) {
    LmsConfig c = config(s.params);
    c.desired = s.params.four_neighbor ? Desired::four_neighbor : Desired::box;
    state.e = std::make_unique<LmsEngine>(s.width, s.height, c);
  }
  void step(MethodStep<Params>& s) { state.e->process(s.in, s.out); }
};

constexpr DiagnosticSpec kGatedLmsDiagnostics[] = {
    {"updated-fraction", "1", "share of pixels the gate let update this frame, in [0, 1]"},
};

struct GatedLms : LmsCommon<GatedLmsParams> {
  static constexpr MethodMeta meta{
      "gated-lms",
      "Hardie's gated LMS: LMS towards a Gaussian-filtered desired image, updates halted where "
      "the desired image has not changed by more than a threshold (reduced ghosting)",
      "R. C. Hardie, F. Baxley, B. Brys, P. Hytla, Scene-based nonuniformity correction with "
      "reduced ghosting using a gated LMS algorithm, Optics Express 17(17), pp. 14918-14933, "
      "2009",
      "the desired image is a Gaussian of the corrected frame, so each frame's error spreads "
      "further through the learnt state, and the auto data scale S is mean |Y| of the whole "
      "first frame",
      /*warm_start=*/false,
      /*needs_calibration=*/false,
      kGatedLmsDiagnostics};
  void init(const MethodSetup<Params>& s) {
    LmsConfig c = config(s.params);
    c.desired = Desired::gaussian;
    c.sigma = s.params.sigma;
    c.gated = true;
    c.threshold = s.params.threshold;
    c.gate_since_update = s.params.gate_since_update;
    state.e = std::make_unique<LmsEngine>(s.width, s.height, c);
  }
  void step(MethodStep<Params>& s) {
    state.e->process(s.in, s.out);
    s.diag.set("updated-fraction", state.e->updated_fraction);
  }
};

}  // namespace

IRNUC_REGISTER_METHOD(Lms, lms)
IRNUC_REGISTER_METHOD(GatedLms, gated_lms)

}  // namespace detail
}  // namespace irnuc
