// SPDX-License-Identifier: Apache-2.0
// The `highpass` method: per-pixel temporal high-pass NUC (Scribner et al. 1990), output kept
// in DN by adding back the spatial mean of the low-pass plane.
#include <algorithm>
#include <utility>
#include <vector>

#include "engine/rival_filters.hpp"
#include "framework/state_bounds.hpp"
#include "irnuc/error.hpp"
#include "irnuc/rivals.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

const ParamTable<HighpassParams>& HighpassParams::table() {
  // add() returns the table, so the chain builds it in one expression.
  static const ParamTable<HighpassParams> t = std::move(ParamTable<HighpassParams>().add(
      "time-constant", &HighpassParams::time_constant, 1.0, 1e9,
      "low-pass time constant M in frames: f_k = Y_k/M + (1 - 1/M) f_(k-1) (weight 1/k while "
      "k < M); scene content that stays on a pixel for about M frames is removed with the "
      "nonuniformity"));
  return t;
}

namespace detail {
namespace {

template <class T>
double hp_update(ConstView<T> in, double a, double* f) noexcept {
  double sum = 0;
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    double* fr = f + static_cast<std::ptrdiff_t>(y) * in.width;
    for (int x = 0; x < in.width; ++x) {
      fr[x] += a * (static_cast<double>(row[x]) - fr[x]);
      sum += fr[x];
    }
  }
  return sum;
}

template <class T>
void hp_output(ConstView<T> in, const double* f, double fbar, FrameView<float> out,
               float* bias) noexcept {
  for (int y = 0; y < in.height; ++y) {
    const T* row = in.row(y);
    const std::ptrdiff_t base = static_cast<std::ptrdiff_t>(y) * in.width;
    float* o = out.row(y);
    for (int x = 0; x < in.width; ++x) {
      const double b = f[base + x] - fbar;
      o[x] = static_cast<float>(static_cast<double>(row[x]) - b);
      bias[base + x] = static_cast<float>(b);
    }
  }
}

struct Highpass {
  static constexpr MethodMeta meta{
      "highpass",
      "temporal high-pass: per-pixel recursive low-pass f subtracted, out = Y - f + mean(f)",
      "D. A. Scribner, K. A. Sarkady, J. T. Caulfield, M. R. Kruer, G. Katz, C. J. Gridley, "
      "Nonuniformity correction for staring IR focal plane arrays using scene-based "
      "techniques, Proc. SPIE 1308, pp. 224-233, 1990",
      "the spatial mean of the low-pass plane, mean(f), of every frame"};
  using Params = HighpassParams;
  // The temporal low-pass (double) and the gain and bias planes, all learnt.
  static WorkingBytes working_bytes(int w, int h, const Params&) {
    const std::uint64_t planes = plane_bytes(w, h, sizeof(double) + 2 * sizeof(float));
    return {planes + 4096u, planes};
  }
  struct State {
    std::vector<double> f;    // per-pixel temporal low-pass (DN); double: 1/M increments of
                              // 1e-6 of the level would vanish in float for long windows
    Frame<float> gain, bias;  // sensor-model state: gain 1, bias f − f̄
    // f is a level, the bias f − f̄ a difference of two, the gain always 1.
    void visit(StateVisitor& v, Params&) {
      using namespace state_bounds;
      v.learnt("low-pass", f, kLevelBounds);
      v.learnt("gain", gain, Bounds::equal(1, "the method (gain 1)"));
      v.learnt("offset", bias, Bounds{-2 * kLevel, 2 * kLevel});
    }
  };
  State state;

  void init(const MethodSetup<Params>& s) {
    state.f.assign(static_cast<std::size_t>(s.width) * s.height, 0.0);
    state.gain = Frame<float>(s.width, s.height);
    state.bias = Frame<float>(s.width, s.height);
    std::fill(state.gain.data(), state.gain.data() + state.gain.pixels(), 1.0f);
  }

  void step(MethodStep<Params>& s) {
    auto& im = state;
    const double a = 1.0 / std::min(static_cast<double>(s.frame + 1), s.params.time_constant);
    double sum = 0;
    with_input(s.in, [&](auto v) { sum = hp_update(v, a, im.f.data()); });
    const double fbar = sum / static_cast<double>(im.f.size());
    with_input(s.in, [&](auto v) { hp_output(v, im.f.data(), fbar, s.out, im.bias.data()); });
  }

  CorrectorState view() const { return {state.gain.view(), state.bias.view(), {}, {}, {}}; }
};

}  // namespace

IRNUC_REGISTER_METHOD(Highpass, highpass)

}  // namespace detail
}  // namespace irnuc
