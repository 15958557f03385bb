// SPDX-License-Identifier: Apache-2.0
// The `highpass` method: per-pixel temporal high-pass NUC (Scribner et al. 1990), output kept
// in DN by adding back the spatial mean of the low-pass plane.
#include <algorithm>
#include <vector>

#include "irnuc/error.hpp"
#include "irnuc/rivals.hpp"
#include "method_def.hpp"
#include "rival_filters.hpp"

namespace irnuc {

const ParamTable<HighpassParams>& HighpassParams::table() {
  static const ParamTable<HighpassParams> t = [] {
    ParamTable<HighpassParams> tab;
    tab.add("time-constant", &HighpassParams::time_constant, 1.0, 1e9,
            "low-pass time constant M in frames: f_k = Y_k/M + (1 - 1/M) f_(k-1) (weight 1/k while "
            "k < M); scene content that stays on a pixel for about M frames is removed with the "
            "nonuniformity");
    return tab;
  }();
  return t;
}

namespace detail {
MethodInfo highpass_method() {
  MethodInfo m = define_method<HighpassParams, HighpassCorrector>(
      "highpass",
      "temporal high-pass: per-pixel recursive low-pass f subtracted, out = Y - f + mean(f)",
      "D. A. Scribner, K. A. Sarkady, J. T. Caulfield, M. R. Kruer, G. Katz, C. J. Gridley, "
      "Nonuniformity correction for staring IR focal plane arrays using scene-based "
      "techniques, Proc. SPIE 1308, pp. 224-233, 1990");
  m.whole_frame_stage = "the spatial mean of the low-pass plane, mean(f), of every frame";
  return m;
}
}  // namespace detail

struct HighpassCorrector::Impl {
  std::vector<double> f;    // per-pixel temporal low-pass (DN); double: 1/M increments of
                            // 1e-6 of the level would vanish in float for long windows
  Frame<float> gain, bias;  // sensor-model state: gain 1, bias f − f̄
};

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

}  // namespace

HighpassCorrector::HighpassCorrector(int width, int height, const HighpassParams& params)
    : Corrector(width, height), p_(params), impl_(std::make_unique<Impl>()) {
  HighpassParams::table().validate("highpass", p_);
  impl_->f.assign(static_cast<std::size_t>(width) * height, 0.0);
  impl_->gain = Frame<float>(width, height);
  impl_->bias = Frame<float>(width, height);
  std::fill(impl_->gain.data(), impl_->gain.data() + impl_->gain.pixels(), 1.0f);
}

HighpassCorrector::~HighpassCorrector() = default;

void HighpassCorrector::step(AnyConstView in, FrameView<float> out) {
  auto& im = *impl_;
  const double a = 1.0 / std::min(static_cast<double>(frames() + 1), p_.time_constant);
  double sum = 0;
  detail::with_input(in, [&](auto v) { sum = hp_update(v, a, im.f.data()); });
  const double fbar = sum / static_cast<double>(im.f.size());
  detail::with_input(in, [&](auto v) { hp_output(v, im.f.data(), fbar, out, im.bias.data()); });
}

CorrectorState HighpassCorrector::state() const {
  return {impl_->gain.view(), impl_->bias.view(), {}, {}, {}};
}

void HighpassCorrector::learnt_planes(LearntPlanes& planes) {
  planes.add(impl_->f.data());
  planes.add(impl_->gain.data());
  planes.add(impl_->bias.data());
}

ParamMap HighpassCorrector::effective_params() const { return HighpassParams::table().write(p_); }

void HighpassCorrector::visit_state(StateVisitor& v) {
  v.plane("low-pass", impl_->f);
  v.plane("gain", impl_->gain);
  v.plane("offset", impl_->bias);
}

}  // namespace irnuc
