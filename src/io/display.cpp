// SPDX-License-Identifier: Apache-2.0
// Display stretch of 8/16-bit output (none, fixed, temporally smoothed percentile AGC), the known
// extensions, and the hook through which the optional irnuc::video plugs into the io library.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "io_internal.hpp"

namespace irnuc {

DisplayStretch parse_display(const std::string& text) {
  DisplayStretch d;
  if (text == "auto") {
    d.mode = DisplayStretch::Mode::agc;
    return d;
  }
  if (text == "none") {
    d.mode = DisplayStretch::Mode::none;
    return d;
  }
  if (text.rfind("fixed:", 0) == 0) {
    std::istringstream s(text.substr(6));
    char colon = 0, extra = 0;
    if ((s >> d.lo >> colon >> d.hi) && colon == ':' && !(s >> extra) && std::isfinite(d.lo) &&
        std::isfinite(d.hi) && d.lo < d.hi) {
      d.mode = DisplayStretch::Mode::fixed;
      return d;
    }
  }
  throw InvalidArgument("display '" + text +
                        "' is not auto, none or fixed:LO:HI (finite DN values, LO < HI)");
}

Rational parse_frame_rate(const std::string& text) {
  const auto bad = [&] {
    return InvalidArgument("frame rate '" + text +
                           "' is not a number of frames per second in (0, 1e6] such as 30, "
                           "29.97 or 30000/1001");
  };
  std::istringstream s(text);
  long long num = 0, den = 1;
  char c = 0;
  double v = 0;
  if (text.find('/') != std::string::npos) {
    if (!(s >> num >> c >> den) || c != '/' || (s >> c) || num <= 0 || den <= 0 ||
        num > 1000000LL * den || num > 2147483647 || den > 2147483647)
      throw bad();
    return {static_cast<int>(num), static_cast<int>(den)};
  }
  if (!(s >> v) || (s >> c) || !std::isfinite(v) || v <= 0 || v > 1e6) throw bad();
  // Millis of a frame per second are plenty (29.97 → 29970/1000); whole rates stay n/1.
  const double milli = std::round(v * 1000.0);
  if (milli < 1) throw bad();
  long long n = static_cast<long long>(milli), d = 1000;
  for (const int f : {2, 5}) {
    while (d % f == 0 && n % f == 0) {
      n /= f;
      d /= f;
    }
  }
  return {static_cast<int>(n), static_cast<int>(d)};
}

bool video_enabled() { return io_detail::video_backend() != nullptr; }

}  // namespace irnuc

namespace irnuc::io_detail {

namespace {
std::atomic<const VideoBackend*> g_video{nullptr};
}

void set_video_backend(const VideoBackend* b) { g_video.store(b); }
const VideoBackend* video_backend() { return g_video.load(); }

[[noreturn]] void throw_no_video(const std::string& path) {
#ifdef IRNUC_VIDEO_BUILT
  throw InvalidArgument(
      "is a video, and video support (irnuc::video) is not enabled in this program: link "
      "irnuc::video and call irnuc::enable_video()",
      {path});
#else
  throw InvalidArgument("is a video: irnuc was built without video support (IRNUC_WITH_VIDEO)",
                        {path});
#endif
}

}  // namespace irnuc::io_detail

namespace irnuc {

DisplayMapper::DisplayMapper(const DisplayStretch& s, double out_max) : s_(s), out_max_(out_max) {}

void DisplayMapper::percentiles(const AnyConstView& in, double& lo, double& hi) {
  // A spread-out subsample of at most ~65536 pixels: the 0.5 % tails hold ~330 of them.
  const std::size_t n = static_cast<std::size_t>(in.width) * in.height;
  std::size_t step = std::max<std::size_t>(1, n / 65536);
  if (step > 1 && step % 2 == 0) ++step;  // odd: does not lock onto even column patterns
  sample_.clear();
  for (std::size_t i = 0; i < n; i += step) {
    const int x = static_cast<int>(i % in.width), y = static_cast<int>(i / in.width);
    float v = 0;
    switch (in.type) {
      case PixelType::u8: v = in.as<std::uint8_t>()(x, y); break;
      case PixelType::u16: v = in.as<std::uint16_t>()(x, y); break;
      case PixelType::f32: v = in.as<float>()(x, y); break;
    }
    if (std::isfinite(v)) sample_.push_back(v);
  }
  if (sample_.empty()) {
    lo = 0;
    hi = 1;
    return;
  }
  const std::size_t m = sample_.size();
  const std::size_t ilo = static_cast<std::size_t>(0.005 * static_cast<double>(m - 1));
  const std::size_t ihi = static_cast<std::size_t>(0.995 * static_cast<double>(m - 1));
  std::nth_element(sample_.begin(), sample_.begin() + static_cast<std::ptrdiff_t>(ilo),
                   sample_.end());
  lo = sample_[ilo];
  std::nth_element(sample_.begin(), sample_.begin() + static_cast<std::ptrdiff_t>(ihi),
                   sample_.end());
  hi = sample_[ihi];
}

AnyConstView DisplayMapper::apply(const AnyConstView& in, std::vector<float>& out) {
  double lo = s_.lo, hi = s_.hi;
  if (s_.mode == DisplayStretch::Mode::agc) {
    double flo = 0, fhi = 0;
    percentiles(in, flo, fhi);
    constexpr double kRate = 1.0 / 30.0;  // ~30-frame exponential memory
    if (!started_) {
      lo_ = flo;
      hi_ = fhi;
      started_ = true;
    } else {
      lo_ += kRate * (flo - lo_);
      hi_ += kRate * (fhi - hi_);
    }
    lo = lo_;
    hi = hi_;
  }
  if (!(hi - lo > 1e-6)) hi = lo + 1.0;  // a flat frame maps to black, not to NaN
  const float scale = static_cast<float>(out_max_ / (hi - lo)), off = static_cast<float>(lo);
  out.resize(static_cast<std::size_t>(in.width) * in.height);
  for (int y = 0; y < in.height; ++y) {
    float* o = out.data() + static_cast<std::size_t>(y) * in.width;
    switch (in.type) {
      case PixelType::u8: {
        const auto* r = in.as<std::uint8_t>().row(y);
        for (int x = 0; x < in.width; ++x) o[x] = (static_cast<float>(r[x]) - off) * scale;
        break;
      }
      case PixelType::u16: {
        const auto* r = in.as<std::uint16_t>().row(y);
        for (int x = 0; x < in.width; ++x) o[x] = (static_cast<float>(r[x]) - off) * scale;
        break;
      }
      case PixelType::f32: {
        const auto* r = in.as<float>().row(y);
        for (int x = 0; x < in.width; ++x) o[x] = (r[x] - off) * scale;
        break;
      }
    }
  }
  return io_detail::make_view(PixelType::f32, out.data(), in.width, in.height);
}

}  // namespace irnuc
