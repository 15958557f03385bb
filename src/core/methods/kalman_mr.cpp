// SPDX-License-Identifier: Apache-2.0
// The `kalman-mr` method: parameters and its declaration around the registration (mr_register)
// and the registered-pair Kalman step (mr_update).
#include "irnuc/kalman_mr.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/mr_register.hpp"
#include "engine/mr_update.hpp"
#include "engine/rival_filters.hpp"
#include "framework/state_bounds.hpp"
#include "irnuc/error.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

const ParamTable<KalmanMrParams>& KalmanMrParams::table() {
  using P = KalmanMrParams;
  static const ParamTable<P> t = [] {
    ParamTable<P> tab;
    tab.add("gain-sigma", &P::gain_sigma, 1e-6, 10.0,
            "prior std of the gain g of x = c + g (y - c) + o (unitless)",
            "s / abs(c), clamped to [0.001, 1]; s: robust std of frame 0 around its "
            "4-neighbour mean, c: its mean");
    tab.add("bias-sigma", &P::bias_sigma, 1e-6, 1e7, "prior std of the offset o (DN)", "s");
    tab.add("noise-var", &P::noise_var, 1e-6, 1e14,
            "one frame's readout noise variance (DN^2); a registered pair's is about twice it",
            "(1.4826 * MAD(horizontal differences of Y1 - Y0) / 2)^2, at least 0.25");
    tab.add("beta", &P::beta, 0.9, 1.0,
            "Gauss-Markov memory: (1 - beta^2) sigma^2 is added to the covariance on every "
            "learning frame; closer to 1 averages longer, lower follows drift faster");
    tab.add("edge-weight", &P::edge_weight, 0, 1e4,
            "R grows by this times the squared gradient of the corrected frame (px^2): "
            "interpolation and registration errors scale with it");
    tab.add("outlier", &P::outlier, 0.5, 100,
            "residual test: a registered pair off by more than this many predicted std is left "
            "out (moving objects, occlusions)");
    tab.add("min-shift", &P::min_shift, 0, 100,
            "motion gate (pixels): a frame whose registered shift is smaller teaches nothing, so "
            "a still scene never becomes pattern");
    tab.add("max-shift-error", &P::max_shift_error, 1e-6, 100,
            "registration confidence (pixels): a frame whose shift has a larger standard error "
            "teaches nothing");
    tab.add("key-shift", &P::key_shift, 0, 1024,
            "long baselines (pixels): each moving frame is also paired with a key frame until "
            "the camera moved this far from it; wide shading is learnt from such pairs; 0 "
            "disables");
    tab.add("key-frames", &P::key_frames, 2, 1e6, "largest age of the key frame, frames")
        .used_if([](const P& p) { return p.key_shift > 0; }, "with key-shift 0");
    tab.add("margin", &P::margin, 1, 64, "pixels at the border left out of the pairs");
    tab.add("register-level", &P::register_level, 0, 5,
            "finest pyramid level of the registration: 0 full resolution, 1 half (the "
            "uncorrected pixel pattern biases a full-resolution shift toward zero)");
    return tab;
  }();
  return t;
}

namespace detail {
namespace {

// The last frame's registration and learning.
struct KalmanMrFrameInfo {
  double dx = 0, dy = 0;          // shift, pixels: cur(x) ≈ prev(x + d) (the camera's motion)
  double shift_error = 0;         // standard error of the shift, pixels
  bool learnt = false;            // the frame passed the motion gate and the confidence test
  double used_fraction = 0;       // share of the pixels whose pair was kept
  double key_dx = 0, key_dy = 0;  // shift from the key frame, pixels
  bool key_learnt = false;        // the key-frame pair was used
};

// 1.4826 · MAD of v[0..n) (reorders v).
double robust_std(float* v, std::size_t n) {
  if (n == 0) return 0;
  const float med = median_inplace(v, n);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::fabs(v[i] - med);
  return 1.4826 * median_inplace(v, n);
}

// The diagnostics set_diagnostics reports, in its order. The learnt flag carries the end-of-run
// note: a camera that hardly moves (or zooms, which no translation registers) gives frames that
// teach nothing, and the output is then the raw input with the learnt pattern of the few others.
constexpr DiagnosticSpec kMrDiagnostics[] = {
    {"shift-dx", "px", "registered shift of the frame to the previous one, x (the camera's motion)",
     "shift", "Registered shift to the previous frame"},
    {"shift-dy", "px", "registered shift of the frame to the previous one, y", "shift",
     "Registered shift to the previous frame"},
    {"shift-error", "px", "standard error of the registered shift (max-shift-error gates it)"},
    {"learnt",
     "0 or 1",
     "1 when the frame passed the motion gate (min-shift) and the confidence test and was learnt "
     "from",
     "learning",
     "What the frame taught",
     "",
     false,
     {"no usable shift in {share} of frames: the camera hardly moves or zooms, so the pattern is "
      "learnt from few frames (see min-shift, max-shift-error)",
      0.5, 0.5, 1}},
    {"used-fraction", "1", "share of the pixels whose registered pair was kept, in [0, 1]",
     "learning", "What the frame taught"},
    {"key-dx", "px", "shift of the frame from the key frame, x (the long baseline)", "key_shift",
     "Shift from the key frame"},
    {"key-dy", "px", "shift of the frame from the key frame, y", "key_shift",
     "Shift from the key frame"},
    {"key-learnt", "0 or 1", "1 when the key-frame pair was learnt from", "learning",
     "What the frame taught"},
};

struct KalmanMr {
  static constexpr MethodMeta meta{
      "kalman-mr",
      "motion-registered Kalman: each frame registered to the previous one (global sub-pixel "
      "shift); the two detectors that saw one scene point are updated together so they agree; "
      "a still scene and frame 0 teach nothing",
      "R. C. Hardie, M. M. Hayat, E. Armstrong, B. Yasuda, Scene-based nonuniformity "
      "correction with video sequences and registration, Appl. Opt. 39(8), pp. 1241-1250, "
      "2000; C. Zuo, Q. Chen, G. Gu, X. Sui, Scene-based nonuniformity correction algorithm "
      "based on interframe registration, J. Opt. Soc. Am. A 28(6), pp. 1164-1176, 2011",
      "the global registration of each frame to the previous one",
      /*warm_start=*/false,
      /*needs_calibration=*/false,
      kMrDiagnostics};
  using Params = KalmanMrParams;
  // The multi-resolution filter's per-pixel vectors (previous and current frames raw and
  // registered, g, o and their three covariances, the innovation and its variance: learnt are
  // g, o and the covariances), the gain and bias views, the key frame raw and registered, and
  // the registration pyramids and shift search (about 16 bytes a pixel).
  static WorkingBytes working_bytes(int w, int h, const Params&) {
    return {plane_bytes(w, h, 80) + 64u * (static_cast<std::uint64_t>(w) + h) + 65536u,
            plane_bytes(w, h, 5 * sizeof(float))};
  }
  struct State {
    int w = 0, h = 0;
    std::size_t n = 0;
    std::vector<float> y_prev, y_cur, x_prev, x_cur, g, o, pgg, pgo, poo, nu, ivf;
    mutable Frame<float> gain, bias;
    Pyramid pyr_prev, pyr_cur, pyr_key;
    std::vector<float> y_key, x_key;
    double key_dx = 0, key_dy = 0;  // cur(x) ≈ key(x + key_d)
    long long key_age = -1;         // frames since the key; < 0: no key
    int levels = 1;
    double c = 0;
    double guess_dx = 0, guess_dy = 0;
    KalmanMrFrameInfo info;

    // c and the frames are levels; the correction x = c + g·(y − c) + o has a positive gain g
    // (its mean pinned to 1) within 10^3 and an offset o in DN, its covariance P positive
    // semi-definite like the other Kalman filters'; the corrected pyramids may reach 10^3
    // levels. Shifts are kept only within a third of the frame, the key's age below key-frames.
    void visit(StateVisitor& v, KalmanMrParams& p) {
      using namespace state_bounds;
      State& m = *this;
      const Bounds sx{-w / 3.0, w / 3.0}, sy{-h / 3.0, h / 3.0},
          x_level{-1e3 * kLevel, 1e3 * kLevel};
      v.scalar("gain-sigma", p.gain_sigma);
      v.scalar("bias-sigma", p.bias_sigma);
      v.scalar("noise-var", p.noise_var);
      v.scalar("c", m.c, kLevelBounds);
      v.scalar("guess-dx", m.guess_dx, sx);
      v.scalar("guess-dy", m.guess_dy, sy);
      v.plane("y-prev", m.y_prev, kLevelBounds);
      v.learnt("g", m.g, Bounds{0, 1e3, true});
      v.learnt("o", m.o, kLevelBounds);
      v.learnt("p-gg", m.pgg, kGainVarBounds);
      v.learnt("p-go", m.pgo, kLevelBounds);
      v.learnt("p-oo", m.poo, kLevelVarBounds);
      v.covariance("p-go", m.pgg.data(), m.pgo.data(), m.poo.data(), m.n);
      v.whole("key-age", m.key_age, -1, std::max(p.key_frames, 0));
      v.scalar("key-dx", m.key_dx, sx);
      v.scalar("key-dy", m.key_dy, sy);
      v.plane("y-key", m.y_key, kLevelBounds);
      for (int l = 0; l < m.levels; ++l) v.plane("key-pyramid", m.pyr_key.plane(l), x_level);
      for (int l = 0; l < m.levels; ++l)
        v.plane("registration-pyramid", m.pyr_prev.plane(l), x_level);
    }

    PairState st() { return {g.data(), o.data(), pgg.data(), pgo.data(), poo.data(), c}; }

    void make_key() {
      y_key = y_cur;
      pyr_key.build(x_cur.data(), w, h, levels);
      key_dx = key_dy = 0;
      key_age = 0;
    }

    // The long-baseline pair of a frame whose lag-1 shift is d: registered directly to the key
    // frame (guess: the key shift plus d), learnt from when the camera moved this frame, the
    // key renewed when it is far, old or lost.
    void key_step(const KalmanMrParams& p, bool tracked, bool moving, double dx, double dy,
                  const PairParams& pp) {
      if (key_age < 0 || !tracked) {
        make_key();
        return;
      }
      ++key_age;
      const int finest = std::min(p.register_level, levels - 1);
      const Shift ks =
          register_translation(pyr_key, pyr_cur, key_dx + dx, key_dy + dy, finest, p.margin);
      const bool ok = ks.valid && ks.se <= p.max_shift_error && std::fabs(ks.dx) < w / 3.0 &&
                      std::fabs(ks.dy) < h / 3.0;
      if (!ok) {
        make_key();
        return;
      }
      key_dx = ks.dx;
      key_dy = ks.dy;
      info.key_dx = ks.dx;
      info.key_dy = ks.dy;
      // Lag 1 already is the previous frame; a key one frame old adds nothing.
      if (moving && key_age >= 2 && std::hypot(ks.dx, ks.dy) >= p.min_shift) {
        PairState s = st();
        pair_correct(y_key.data(), s, x_key.data(), n);
        // x_cur holds the frame corrected before the lag-1 update; recompute with the state now.
        pair_correct(y_cur.data(), s, x_cur.data(), n);
        const PairStats ps = pair_update(y_key.data(), y_cur.data(), x_key.data(), x_cur.data(), s,
                                         w, h, ks.dx, ks.dy, pp, nu.data(), ivf.data());
        info.key_learnt = ps.used > 0;
      }
      if (std::hypot(key_dx, key_dy) >= p.key_shift || key_age >= p.key_frames) make_key();
    }
  };
  State state;

  void init(const MethodSetup<Params>& su) {
    State& m = state;
    m.w = su.width;
    m.h = su.height;
    m.n = static_cast<std::size_t>(su.width) * su.height;
    for (auto* v : {&m.y_prev, &m.y_cur, &m.x_prev, &m.x_cur, &m.g, &m.o, &m.pgg, &m.pgo, &m.poo,
                    &m.nu, &m.ivf, &m.y_key, &m.x_key})
      v->assign(m.n, 0.0f);
    std::fill(m.g.begin(), m.g.end(), 1.0f);
    m.gain = Frame<float>(su.width, su.height);
    m.bias = Frame<float>(su.width, su.height);
    m.levels = detail::pyramid_levels(su.width, su.height);
    // Build once so that the pyramids own their memory before the first frame.
    m.pyr_prev.build(m.x_prev.data(), su.width, su.height, m.levels);
    m.pyr_cur.build(m.x_cur.data(), su.width, su.height, m.levels);
    m.pyr_key.build(m.x_key.data(), su.width, su.height, m.levels);
  }

  // The last frame's registration and learning, as named diagnostics.
  void set_diagnostics(Diagnostics& d) const noexcept {
    const KalmanMrFrameInfo& i = state.info;
    d.set("shift-dx", i.dx);
    d.set("shift-dy", i.dy);
    d.set("shift-error", i.shift_error);
    d.set("learnt", i.learnt ? 1 : 0);
    d.set("used-fraction", i.used_fraction);
    d.set("key-dx", i.key_dx);
    d.set("key-dy", i.key_dy);
    d.set("key-learnt", i.key_learnt ? 1 : 0);
  }

  void step(MethodStep<Params>& io) {
    State& m = state;
    Params& p_ = io.params;
    const int w = m.w, h = m.h;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    copy_with_range(io.in, m.y_cur.data(), lo, hi);
    const bool first = io.frame == 0;
    m.info = KalmanMrFrameInfo{};
    if (first) {
      double sum = 0;
      for (float v : m.y_cur) sum += v;
      m.c = sum / static_cast<double>(m.n);
      // Deviation from the 4-neighbour mean: a white pattern of std s gives std 1.118·s.
      std::size_t k = 0;
      for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          m.nu[k++] = m.y_cur[i] -
                      0.25f * (m.y_cur[i - 1] + m.y_cur[i + 1] + m.y_cur[i - w] + m.y_cur[i + w]);
        }
      const double s = std::max(0.5, robust_std(m.nu.data(), k) / 1.118);
      if (!p_.bias_sigma) p_.bias_sigma = s;
      if (!p_.gain_sigma) p_.gain_sigma = std::clamp(s / std::max(std::fabs(m.c), 1e-9), 1e-3, 1.0);
      const float vg = static_cast<float>(*p_.gain_sigma * *p_.gain_sigma);
      const float vo = static_cast<float>(*p_.bias_sigma * *p_.bias_sigma);
      std::fill(m.g.begin(), m.g.end(), 1.0f);
      std::fill(m.o.begin(), m.o.end(), 0.0f);
      std::fill(m.pgg.begin(), m.pgg.end(), vg);
      std::fill(m.pgo.begin(), m.pgo.end(), 0.0f);
      std::fill(m.poo.begin(), m.poo.end(), vo);
      std::copy(m.y_cur.begin(), m.y_cur.end(), m.x_cur.begin());
      // No registration or key yet, as in a fresh corrector (a loaded state of no frame may
      // hold others).
      m.guess_dx = m.guess_dy = 0;
      m.key_dx = m.key_dy = 0;
      m.key_age = -1;
    } else {
      if (!p_.noise_var) {
        std::size_t k = 0;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x + 1 < w; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * w + x;
            m.nu[k++] = (m.y_cur[i + 1] - m.y_prev[i + 1]) - (m.y_cur[i] - m.y_prev[i]);
          }
        const double st = std::max(0.5, robust_std(m.nu.data(), k) / 2);
        p_.noise_var = st * st;
      }
      PairState s = m.st();
      pair_correct(m.y_cur.data(), s, m.x_cur.data(), m.n);
      m.pyr_cur.build(m.x_cur.data(), w, h, m.levels);
      const int finest = std::min(p_.register_level, m.levels - 1);
      const Shift sh =
          register_translation(m.pyr_prev, m.pyr_cur, m.guess_dx, m.guess_dy, finest, p_.margin);
      m.info.dx = sh.dx;
      m.info.dy = sh.dy;
      m.info.shift_error = sh.valid ? sh.se : std::numeric_limits<double>::infinity();
      const bool moved = std::hypot(sh.dx, sh.dy) >= p_.min_shift;
      const bool inside = std::fabs(sh.dx) < w / 3.0 && std::fabs(sh.dy) < h / 3.0;
      const double b2 = 1 - p_.beta * p_.beta;
      PairParams pp{*p_.noise_var,
                    p_.edge_weight,
                    p_.outlier,
                    b2 * *p_.gain_sigma * *p_.gain_sigma,
                    b2 * *p_.bias_sigma * *p_.bias_sigma,
                    p_.margin};
      const bool learn = sh.valid && sh.se <= p_.max_shift_error && moved && inside;
      if (learn) {
        pair_correct(m.y_prev.data(), s, m.x_prev.data(), m.n);
        const PairStats ps =
            pair_update(m.y_prev.data(), m.y_cur.data(), m.x_prev.data(), m.x_cur.data(), s, w, h,
                        sh.dx, sh.dy, pp, m.nu.data(), m.ivf.data());
        m.info.learnt = ps.used > 0;
        m.info.used_fraction = static_cast<double>(ps.used) / static_cast<double>(m.n);
      }
      m.guess_dx = sh.valid && inside ? sh.dx : 0.0;
      m.guess_dy = sh.valid && inside ? sh.dy : 0.0;
      if (p_.key_shift > 0) m.key_step(p_, sh.valid && inside, learn, sh.dx, sh.dy, pp);
      std::swap(m.pyr_prev, m.pyr_cur);
    }
    if (first) m.pyr_prev.build(m.x_cur.data(), w, h, m.levels);
    // Output with the updated state, bounded like the other methods: [min − range, max + range].
    const float range = hi - lo, blo = lo - range, bhi = hi + range;
    const float c = static_cast<float>(m.c);
    set_diagnostics(io.diag);
    for (int y = 0; y < h; ++y) {
      const std::size_t b = static_cast<std::size_t>(y) * w;
      float* o = io.out.row(y);
      for (int x = 0; x < w; ++x) {
        const std::size_t i = b + x;
        o[x] = std::clamp(c + m.g[i] * (m.y_cur[i] - c) + m.o[i], blo, bhi);
      }
    }
    std::swap(m.y_prev, m.y_cur);
  }

  CorrectorState view() const {
    // y = A·x + B with x = c + g (y − c) + o: A = 1/g, B = c − (c + o)/g.
    const State& m = state;
    for (std::size_t i = 0; i < m.n; ++i) {
      const double g = std::max(static_cast<double>(m.g[i]), 1e-3);
      m.gain.data()[i] = static_cast<float>(1 / g);
      m.bias.data()[i] = static_cast<float>(m.c - (m.c + m.o[i]) / g);
    }
    return {m.gain.view(), m.bias.view(), {}, {}, {}};
  }
};

}  // namespace

IRNUC_REGISTER_METHOD(KalmanMr, kalman_mr)

}  // namespace detail
}  // namespace irnuc
