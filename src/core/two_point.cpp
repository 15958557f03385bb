// SPDX-License-Identifier: Apache-2.0
// Two-point blackbody calibration and the `two-point` corrector.
#include "irnuc/two_point.hpp"

#include <cmath>

#include "irnuc/error.hpp"
#include "methods_internal.hpp"

namespace irnuc {

namespace detail {
MethodInfo two_point_method() {
  MethodInfo m;
  m.name = "two-point";
  m.summary =
      "two-point blackbody calibration: per-pixel gain and offset from cold and hot "
      "uniform sequences (needs a calibration file)";
  m.citation = "G. Holst, CCD Arrays, Cameras and Displays, SPIE Press 1996 (two-point correction)";
  m.needs_calibration = true;
  m.halo = [](const ParamMap&) { return 0; };  // out = (Y - offset) / gain, pixel by pixel
  m.resolve = [](const ParamMap& given) { return resolve_params("two-point", {}, given); };
  m.make = [](int w, int h, const ParamMap& given,
              const MethodContext& ctx) -> std::unique_ptr<Corrector> {
    resolve_params("two-point", {}, given);
    if (!ctx.calibration)
      throw InvalidArgument(
          "two-point: a calibration is required (irnuc calibrate, then "
          "--calibration FILE)");
    return std::make_unique<TwoPointCorrector>(w, h, *ctx.calibration);
  };
  return m;
}
}  // namespace detail

TemporalMean::TemporalMean(int width, int height)
    : w_(width), h_(height), sum_(static_cast<std::size_t>(width) * height, 0.0) {
  if (width < 1 || height < 1) throw InvalidArgument("TemporalMean: empty frame shape");
}

void TemporalMean::add(AnyConstView f) {
  if (f.width != w_ || f.height != h_)
    throw InvalidArgument("frame is " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                              ", expected " + std::to_string(w_) + "x" + std::to_string(h_),
                          {"", n_});
  std::size_t i = 0;
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x, ++i) {
      switch (f.type) {
        case PixelType::u8: sum_[i] += f.as<std::uint8_t>()(x, y); break;
        case PixelType::u16: sum_[i] += f.as<std::uint16_t>()(x, y); break;
        case PixelType::f32: sum_[i] += f.as<float>()(x, y); break;
      }
    }
  ++n_;
}

Frame<double> TemporalMean::mean() const {
  if (n_ == 0) throw InvalidArgument("TemporalMean: no frames were added");
  Frame<double> m(w_, h_);
  for (std::size_t i = 0; i < sum_.size(); ++i) m.data()[i] = sum_[i] / static_cast<double>(n_);
  return m;
}

Calibration two_point_calibration(const Frame<double>& cold, const Frame<double>& hot) {
  if (cold.width() != hot.width() || cold.height() != hot.height())
    throw InvalidArgument("two-point: cold is " + std::to_string(cold.width()) + "x" +
                          std::to_string(cold.height()) + " but hot is " +
                          std::to_string(hot.width()) + "x" + std::to_string(hot.height()));
  const std::size_t n = cold.pixels();
  if (n == 0) throw InvalidArgument("two-point: empty frames");
  double cs = 0, hs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cs += cold.data()[i];
    hs += hot.data()[i];
  }
  const double C = cs / static_cast<double>(n), H = hs / static_cast<double>(n);
  if (!(H > C))
    throw InvalidArgument("two-point: the hot sequence (mean " + std::to_string(H) +
                          ") is not warmer than the cold one (mean " + std::to_string(C) + ")");
  Calibration cal{Frame<float>(cold.width(), cold.height()),
                  Frame<float>(cold.width(), cold.height())};
  const double min_step = 1e-6 * (H - C);
  for (std::size_t i = 0; i < n; ++i) {
    const double c = cold.data()[i], h = hot.data()[i];
    if (h - c > min_step) {
      const double g = (H - C) / (h - c);
      cal.gain.data()[i] = static_cast<float>(g);
      cal.offset.data()[i] = static_cast<float>(C - g * c);
    } else {
      cal.gain.data()[i] = 0.0f;
      cal.offset.data()[i] = static_cast<float>(0.5 * (C + H));
    }
  }
  return cal;
}

TwoPointCorrector::TwoPointCorrector(int width, int height, const Calibration& cal)
    : Corrector(width, height), gain_(cal.gain.clone()), offset_(cal.offset.clone()) {
  if (cal.gain.width() != width || cal.gain.height() != height || cal.offset.width() != width ||
      cal.offset.height() != height)
    throw InvalidArgument("two-point: the calibration is " + std::to_string(cal.gain.width()) +
                          "x" + std::to_string(cal.gain.height()) + " but frames are " +
                          std::to_string(width) + "x" + std::to_string(height));
  for (const Frame<float>* f : {&gain_, &offset_})
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if (!std::isfinite((*f)(x, y)))
          throw InvalidArgument(std::string("two-point: the calibration's ") +
                                (f == &gain_ ? "gain" : "offset") + " at pixel (" +
                                std::to_string(x) + "," + std::to_string(y) + ") is " +
                                std::to_string((*f)(x, y)) + ", not a finite number");
}

template <class In>
static void apply(ConstView<In> in, FrameView<float> out, const float* g, const float* o) noexcept {
  for (int y = 0; y < in.height; ++y) {
    const In* r = in.row(y);
    float* w = out.row(y);
    const std::size_t base = static_cast<std::size_t>(y) * in.width;
    for (int x = 0; x < in.width; ++x) w[x] = g[base + x] * static_cast<float>(r[x]) + o[base + x];
  }
}

void TwoPointCorrector::step(AnyConstView in, FrameView<float> out) {
  switch (in.type) {
    case PixelType::u8: apply(in.as<std::uint8_t>(), out, gain_.data(), offset_.data()); break;
    case PixelType::u16: apply(in.as<std::uint16_t>(), out, gain_.data(), offset_.data()); break;
    case PixelType::f32: apply(in.as<float>(), out, gain_.data(), offset_.data()); break;
  }
}

CorrectorState TwoPointCorrector::state() const {
  CorrectorState s;
  s.gain = gain_.view();
  s.bias = offset_.view();
  return s;
}

void TwoPointCorrector::visit_state(StateVisitor& v) {
  v.plane("gain", gain_);
  v.plane("offset", offset_);
}

}  // namespace irnuc
