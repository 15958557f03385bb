// SPDX-License-Identifier: Apache-2.0
// The `cs` method: constant statistics NUC (Harris & Chiang 1997) with recursive temporal
// mean and mean absolute deviation, rescaled to the array-average detector.
#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "engine/rival_filters.hpp"
#include "framework/state_bounds.hpp"
#include "irnuc/error.hpp"
#include "irnuc/rivals.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

const ParamTable<CsParams>& CsParams::table() {
  // add() returns the table, so the chain builds it in one expression.
  static const ParamTable<CsParams> t = std::move(
      ParamTable<CsParams>()
          .add("window", &CsParams::window, 1.0, 1e9,
               "time constant N in frames of the recursive temporal mean m and mean absolute "
               "deviation s: frame k has weight 1/min(k, N) (running mean for k <= N, "
               "exponential window after); longer windows make the constant-statistics "
               "assumption hold better but follow drift more slowly")
          .add("max-gain", &CsParams::max_gain, 1.0, 1000.0,
               "largest correction gain mean(s)/s: a detector whose deviation s is below "
               "mean(s)/max-gain (nearly stuck, dead, saturated) is corrected with this gain, so a "
               "blip on it is amplified at most max-gain times"));
  return t;
}

namespace detail {
namespace {

// Pass 1: recursive statistics; returns the sums of m and s for the array averages.
template <class T>
void cs_update(ConstView<T> in, double a, double* m, double* s, double& sum_m,
               double& sum_s) noexcept {
  double sm = 0, ss = 0;
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    double* mr = m + static_cast<std::ptrdiff_t>(y) * in.width;
    double* sr = s + static_cast<std::ptrdiff_t>(y) * in.width;
    for (int x = 0; x < in.width; ++x) {
      const double v = static_cast<double>(row[x]);
      mr[x] += a * (v - mr[x]);
      const double d = v >= mr[x] ? v - mr[x] : mr[x] - v;
      sr[x] += a * (d - sr[x]);
      sm += mr[x];
      ss += sr[x];
    }
  }
  sum_m = sm;
  sum_s = ss;
}

// Pass 2: out = m̄ + (Y − m)·s̄/max(s, s_min), and the equivalent gain/bias planes.
template <class T>
void cs_output(ConstView<T> in, const double* m, const double* s, double mbar, double sbar,
               double s_min, FrameView<float> out, float* gain, float* bias) noexcept {
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    const std::ptrdiff_t base = static_cast<std::ptrdiff_t>(y) * in.width;
    float* o = out.row(y);
    for (int x = 0; x < in.width; ++x) {
      const double se = std::max(s[base + x], s_min);
      const double g = sbar / se;  // correction gain 1/A
      o[x] = static_cast<float>(mbar + (static_cast<double>(row[x]) - m[base + x]) * g);
      // A = se/s̄ is undefined while s̄ = 0 (first frame): the output is then m̄ = Y − (m − m̄).
      const double A = sbar > 0 ? se / sbar : 1.0;
      gain[base + x] = static_cast<float>(A);
      bias[base + x] = static_cast<float>(m[base + x] - A * mbar);
    }
  }
}

struct Cs {
  static constexpr MethodMeta meta{
      "cs",
      "constant statistics: per-pixel recursive temporal mean and mean absolute deviation, "
      "out = mean(m) + (Y - m) mean(s)/s",
      "J. G. Harris, Y.-M. Chiang, Nonuniformity Correction Using the Constant-Statistics "
      "Constraint: Analog and Digital Implementations, Proc. SPIE 3061, pp. 895-905, 1997",
      "the array averages mean(m) and mean(s) of every frame"};
  using Params = CsParams;
  // The temporal mean and deviation (double) and the gain and bias planes, all learnt.
  static WorkingBytes working_bytes(int w, int h, const Params&) {
    const std::uint64_t planes = plane_bytes(w, h, 2 * sizeof(double) + 2 * sizeof(float));
    return {planes + 4096u, planes};
  }
  struct State {
    std::vector<double> m, s;  // per-pixel temporal mean and mean absolute deviation (DN)
    Frame<float> gain, bias;   // sensor-model state: out = (Y − bias)/gain
    // The gain A = max(s, s̄/max-gain)/s̄ is positive (1 before s̄ > 0) and the offset finite;
    // both are rewritten from m and s on every frame.
    void visit(StateVisitor& v, Params&) {
      using namespace state_bounds;
      v.learnt("mean", m, kLevelBounds);
      v.learnt("deviation", s, kSpreadBounds);
      v.learnt("gain", gain, Bounds{0, std::numeric_limits<double>::max(), true});
      v.learnt("offset", bias, Bounds{});
    }
  };
  State state;

  void init(const MethodSetup<Params>& su) {
    const std::size_t n = static_cast<std::size_t>(su.width) * su.height;
    state.m.assign(n, 0.0);
    state.s.assign(n, 0.0);
    state.gain = Frame<float>(su.width, su.height);
    state.bias = Frame<float>(su.width, su.height);
    // A = 1 until the first frame gives s̄ (as cs_output writes while s̄ = 0).
    std::fill(state.gain.data(), state.gain.data() + state.gain.pixels(), 1.0f);
  }

  void step(MethodStep<Params>& st) {
    auto& im = state;
    const double k = static_cast<double>(st.frame + 1);
    const double a = 1.0 / std::min(k, st.params.window);
    double sum_m = 0, sum_s = 0;
    with_input(st.in, [&](auto v) { cs_update(v, a, im.m.data(), im.s.data(), sum_m, sum_s); });
    const double n = static_cast<double>(im.m.size());
    const double mbar = sum_m / n, sbar = sum_s / n;
    // A nearly stuck pixel has s ≈ 0, and s̄/s would turn a 3 DN blip on it into thousands:
    // the floor s̄/max-gain bounds the gain (and keeps a truly constant pixel, Y = m, at m̄).
    const double s_min = std::max(sbar / st.params.max_gain, std::numeric_limits<double>::min());
    with_input(st.in, [&](auto v) {
      cs_output(v, im.m.data(), im.s.data(), mbar, sbar, s_min, st.out, im.gain.data(),
                im.bias.data());
    });
  }

  CorrectorState view() const { return {state.gain.view(), state.bias.view(), {}, {}, {}}; }
};

}  // namespace

IRNUC_REGISTER_METHOD(Cs, cs)

}  // namespace detail
}  // namespace irnuc
