// SPDX-License-Identifier: Apache-2.0
// Two-point blackbody calibration and the `two-point` corrector.
#include "irnuc/two_point.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "framework/state_bounds.hpp"
#include "irnuc/error.hpp"
#include "methods/method_def.hpp"

namespace irnuc {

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

void check_calibration(const Calibration& cal, const std::string& source) {
  const int w = cal.gain.width();
  for (const Frame<float>* plane : {&cal.gain, &cal.offset}) {
    const bool gain = plane == &cal.gain;
    const float* v = plane->data();
    for (std::size_t i = 0; i < plane->pixels(); ++i) {
      const double x = v[i];
      const bool ok =
          gain ? (x >= 0 && x <= kMaxCalibrationGain) : std::fabs(x) <= kMaxCalibrationOffset;
      if (ok) continue;
      std::ostringstream m;
      m << "the calibration's " << (gain ? "gain" : "offset") << " at pixel ("
        << i % static_cast<std::size_t>(w) << ", " << i / static_cast<std::size_t>(w) << ") is "
        << (std::isnan(x)   ? "NaN"
            : std::isinf(x) ? "an infinity"
                            : "");
      if (std::isfinite(x)) m << x;
      m << ": "
        << (gain ? "a gain must be 0 (a dead pixel) or in (0, 1000]"
                 : "an offset must be within +-2^36 DN");
      throw DataError(m.str(), {source});
    }
  }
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
  const double min_step = (H - C) / kMaxCalibrationGain;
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

namespace detail {
namespace {

template <class In>
void apply(ConstView<In> in, FrameView<float> out, const float* g, const float* o) noexcept {
  for (int y = 0; y < in.height; ++y) {
    const In* r = in.row(y);
    float* w = out.row(y);
    const std::size_t base = static_cast<std::size_t>(y) * in.width;
    for (int x = 0; x < in.width; ++x) w[x] = g[base + x] * static_cast<float>(r[x]) + o[base + x];
  }
}

// The method has no parameters.
struct TwoPointParams {
  static const ParamTable<TwoPointParams>& table() {
    static const ParamTable<TwoPointParams> t;
    return t;
  }
};

struct TwoPoint {
  static constexpr MethodMeta meta{
      "two-point",
      "two-point blackbody calibration: per-pixel gain and offset from cold and hot "
      "uniform sequences (needs a calibration file)",
      "G. Holst, CCD Arrays, Cameras and Displays, SPIE Press 1996 (two-point correction)",
      nullptr,
      /*warm_start=*/false,
      /*needs_calibration=*/true};
  using Params = TwoPointParams;
  // The calibration's gain and offset planes (fixed, not learnt).
  static WorkingBytes working_bytes(int w, int h, const Params&) {
    return {plane_bytes(w, h, 2 * sizeof(float)) + 4096u, 0};
  }
  static int halo(const ParamMap&) { return 0; }  // out = gain·Y + offset, pixel by pixel
  // The state's planes are the calibration (State::visit); their values are checked when the
  // state is loaded into the corrector built from it.
  static void calibration_of_state(const SavedState& s, Calibration& cal) {
    const StatePlane *g = s.find("gain"), *o = s.find("offset");
    const std::size_t n = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height);
    if (!g || !o || g->is_f64 || o->is_f64 || g->size() != n || o->size() != n)
      throw DataError("the two-point state lacks its float32 gain and offset planes of " +
                      std::to_string(s.width) + "x" + std::to_string(s.height) + " pixels");
    cal = {Frame<float>(s.width, s.height), Frame<float>(s.width, s.height)};
    std::copy(g->f32.begin(), g->f32.end(), cal.gain.data());
    std::copy(o->f32.begin(), o->f32.end(), cal.offset.data());
  }
  struct State {
    Frame<float> gain, offset;  // the calibration: fixed, not learnt
    // As two_point_calibration() makes them: a gain (H − C)/(h − c) with h − c above 10^-6 of
    // H − C, or 0 for a pixel that did not respond, and an offset C − gain·c of 16-bit levels.
    void visit(StateVisitor& v, Params&) {
      using namespace state_bounds;
      v.plane("gain", gain, Bounds{0, 1e6});
      v.plane("offset", offset, Bounds{-1e6 * kInputRange, 1e6 * kInputRange});
    }
  };
  State state;

  void init(const MethodSetup<Params>& s) {
    if (!s.ctx.calibration)
      throw InvalidArgument(
          "two-point: a calibration is required (irnuc calibrate, then "
          "--calibration FILE)");
    const Calibration& cal = *s.ctx.calibration;
    const int width = s.width, height = s.height;
    if (cal.gain.width() != width || cal.gain.height() != height || cal.offset.width() != width ||
        cal.offset.height() != height)
      throw InvalidArgument("two-point: the calibration is " + std::to_string(cal.gain.width()) +
                            "x" + std::to_string(cal.gain.height()) + " but frames are " +
                            std::to_string(width) + "x" + std::to_string(height));
    for (const Frame<float>* f : {&cal.gain, &cal.offset})
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
          if (!std::isfinite((*f)(x, y)))
            throw InvalidArgument(std::string("two-point: the calibration's ") +
                                  (f == &cal.gain ? "gain" : "offset") + " at pixel (" +
                                  std::to_string(x) + "," + std::to_string(y) + ") is " +
                                  std::to_string((*f)(x, y)) + ", not a finite number");
    check_calibration(cal, "");
    state.gain = cal.gain.clone();
    state.offset = cal.offset.clone();
  }

  void step(MethodStep<Params>& s) {
    const float *g = state.gain.data(), *o = state.offset.data();
    switch (s.in.type) {
      case PixelType::u8: apply(s.in.as<std::uint8_t>(), s.out, g, o); break;
      case PixelType::u16: apply(s.in.as<std::uint16_t>(), s.out, g, o); break;
      case PixelType::f32: apply(s.in.as<float>(), s.out, g, o); break;
    }
  }

  CorrectorState view() const {
    CorrectorState c;
    c.gain = state.gain.view();
    c.bias = state.offset.view();
    return c;
  }
};

}  // namespace

IRNUC_REGISTER_METHOD(TwoPoint, two_point)

}  // namespace detail
}  // namespace irnuc
