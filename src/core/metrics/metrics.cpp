// SPDX-License-Identifier: Apache-2.0
// Image quality metrics: RMSE (and eq. 8), global Q (eq. 9), windowed UQI by summed-area
// tables, PSNR, roughness, column/row stripe noise and temporal-difference sharpness.
#include "irnuc/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "irnuc/boxmean.hpp"
#include "irnuc/error.hpp"

namespace irnuc {
namespace {

void check_one(const char* fn, ConstView<float> img) {
  if (img.empty()) throw InvalidArgument(std::string(fn) + ": empty image");
}

void check_pair(const char* fn, ConstView<float> t, ConstView<float> c) {
  check_one(fn, t);
  check_one(fn, c);
  if (t.width != c.width || t.height != c.height)
    throw InvalidArgument(std::string(fn) + ": truth is " + std::to_string(t.width) + "x" +
                          std::to_string(t.height) + " but test is " + std::to_string(c.width) +
                          "x" + std::to_string(c.height));
}

double sum_sq_diff(ConstView<float> t, ConstView<float> c) {
  double s = 0;
  for (int y = 0; y < t.height; ++y) {
    const float* a = t.row(y);
    const float* b = c.row(y);
    for (int x = 0; x < t.width; ++x) {
      const double d = static_cast<double>(a[x]) - b[x];
      s += d * d;
    }
  }
  return s;
}

double mean_of(ConstView<float> v) {
  double s = 0;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) s += v(x, y);
  return s / static_cast<double>(v.pixels());
}

// The Q of eq. 9 from means, variances and covariance, with 0/0 factors taken as 1 (the two
// images agree on that feature; see metrics.hpp).
double q_from_stats(double mt, double mc, double vt, double vc, double cov) {
  const double lum_den = mt * mt + mc * mc;
  const double lum = lum_den == 0 ? 1.0 : 2 * mt * mc / lum_den;
  const double cs_den = vt + vc;
  const double cs = cs_den == 0 ? 1.0 : 2 * cov / cs_den;
  return lum * cs;
}

// N−1 standard deviation of v; 0 for fewer than two values.
double std_n1(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// Means of the lines, minus their 9-tap moving average clipped to the existing lines, then the
// N−1 standard deviation of those residuals.
double line_noise(const std::vector<double>& means) {
  const int n = static_cast<int>(means.size());
  std::vector<double> prefix(means.size() + 1, 0.0);
  for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + means[i];
  std::vector<double> resid(means.size());
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - 4), hi = std::min(n - 1, i + 4);
    resid[i] = means[i] - (prefix[hi + 1] - prefix[lo]) / (hi - lo + 1);
  }
  return std_n1(resid);
}

}  // namespace

double rmse(ConstView<float> truth, ConstView<float> test) {
  check_pair("rmse", truth, test);
  return std::sqrt(sum_sq_diff(truth, test) / static_cast<double>(truth.pixels()));
}

double rmse_paper(ConstView<float> truth, ConstView<float> test) {
  check_pair("rmse_paper", truth, test);
  return std::sqrt(sum_sq_diff(truth, test)) / static_cast<double>(truth.pixels());
}

double q_index(ConstView<float> truth, ConstView<float> test) {
  check_pair("q_index", truth, test);
  // Two passes: the deviations of a constant image from its (exact) mean are exactly 0, so
  // the degenerate cases are recognised exactly.
  const double mt = mean_of(truth), mc = mean_of(test);
  double stt = 0, scc = 0, stc = 0;
  for (int y = 0; y < truth.height; ++y) {
    const float* a = truth.row(y);
    const float* b = test.row(y);
    for (int x = 0; x < truth.width; ++x) {
      const double dt = a[x] - mt, dc = b[x] - mc;
      stt += dt * dt;
      scc += dc * dc;
      stc += dt * dc;
    }
  }
  const double n1 = static_cast<double>(std::max<std::size_t>(truth.pixels() - 1, 1));
  return q_from_stats(mt, mc, stt / n1, scc / n1, stc / n1);
}

double uqi(ConstView<float> truth, ConstView<float> test, int window) {
  check_pair("uqi", truth, test);
  const int w = truth.width, h = truth.height;
  if (window < 1 || window > std::min(w, h))
    throw InvalidArgument("uqi: window must be in [1, " + std::to_string(std::min(w, h)) +
                          "] for a " + std::to_string(w) + "x" + std::to_string(h) +
                          " image, got " + std::to_string(window));
  // Sums of the mean-removed images keep the table entries small, which keeps the
  // cancellation error of the window differences small; variances do not change.
  const double st = mean_of(truth), sc = mean_of(test);
  const int R = window + 1;  // ring of summed-area-table rows: r−window .. r
  const std::size_t W1 = static_cast<std::size_t>(w) + 1;
  const std::size_t cells = static_cast<std::size_t>(R) * W1;
  std::vector<double> sa(cells, 0.0), sb(cells, 0.0), saa(cells, 0.0), sbb(cells, 0.0),
      sab(cells, 0.0);
  // Counts of neighbour pairs that differ: horizontal (x−1, x) and vertical (y−1, y), per
  // image. A window is constant exactly when it contains no differing pair.
  std::vector<std::int64_t> ht(cells, 0), vt(cells, 0), hc(cells, 0), vc(cells, 0);

  const double N = static_cast<double>(window) * window;
  const double n1 = std::max(N - 1, 1.0);
  // One image's window mean and variance; a constant window (no sample differs from its
  // neighbour) is exact, as the shifted sums' rounding would give it a tiny variance.
  struct Moments {
    double mean, var;
  };
  const auto moments = [&](bool constant, float first, double shift, double sum, double sum_sq) {
    if (constant) return Moments{first, 0.0};
    return Moments{shift + sum / N, std::max(0.0, (sum_sq - sum * sum / N) / n1)};
  };
  double qsum = 0;
  for (int r = 1; r <= h; ++r) {
    const std::size_t cur = static_cast<std::size_t>(r % R) * W1;
    const std::size_t prv = static_cast<std::size_t>((r - 1) % R) * W1;
    const int y = r - 1;
    const float* ta = truth.row(y);
    const float* ca = test.row(y);
    const float* tu = y > 0 ? truth.row(y - 1) : nullptr;
    const float* cu = y > 0 ? test.row(y - 1) : nullptr;
    double ra = 0, rb = 0, raa = 0, rbb = 0, rab = 0;
    std::int64_t rht = 0, rvt = 0, rhc = 0, rvc = 0;
    for (int x = 0; x < w; ++x) {
      const double a = ta[x] - st, b = ca[x] - sc;
      ra += a;
      rb += b;
      raa += a * a;
      rbb += b * b;
      rab += a * b;
      if (x > 0) {
        rht += ta[x] != ta[x - 1];
        rhc += ca[x] != ca[x - 1];
      }
      if (tu) {
        rvt += ta[x] != tu[x];
        rvc += ca[x] != cu[x];
      }
      const std::size_t i = static_cast<std::size_t>(x) + 1;
      sa[cur + i] = sa[prv + i] + ra;
      sb[cur + i] = sb[prv + i] + rb;
      saa[cur + i] = saa[prv + i] + raa;
      sbb[cur + i] = sbb[prv + i] + rbb;
      sab[cur + i] = sab[prv + i] + rab;
      ht[cur + i] = ht[prv + i] + rht;
      vt[cur + i] = vt[prv + i] + rvt;
      hc[cur + i] = hc[prv + i] + rhc;
      vc[cur + i] = vc[prv + i] + rvc;
    }
    if (r < window) continue;
    const int y0 = r - window;
    const std::size_t top = static_cast<std::size_t>(y0 % R) * W1;
    const std::size_t top1 = static_cast<std::size_t>((y0 + 1) % R) * W1;
    const std::size_t bot = cur;
    auto rect = [&](const auto& s, std::size_t t, std::size_t x1, std::size_t x2) {
      return s[bot + x2] - s[t + x2] - s[bot + x1] + s[t + x1];
    };
    for (int x0 = 0; x0 + window <= w; ++x0) {
      const std::size_t x1 = static_cast<std::size_t>(x0), x2 = x1 + window;
      const bool const_t = rect(ht, top, x1 + 1, x2) == 0 && rect(vt, top1, x1, x2) == 0;
      const bool const_c = rect(hc, top, x1 + 1, x2) == 0 && rect(vc, top1, x1, x2) == 0;
      const double Sa = rect(sa, top, x1, x2), Sb = rect(sb, top, x1, x2);
      const Moments t = moments(const_t, truth(x0, y0), st, Sa, rect(saa, top, x1, x2));
      const Moments c = moments(const_c, test(x0, y0), sc, Sb, rect(sbb, top, x1, x2));
      const double cov = (const_t || const_c) ? 0.0 : (rect(sab, top, x1, x2) - Sa * Sb / N) / n1;
      qsum += q_from_stats(t.mean, c.mean, t.var, c.var, cov);
    }
  }
  const double windows = static_cast<double>(w - window + 1) * (h - window + 1);
  return qsum / windows;
}

double psnr(ConstView<float> truth, ConstView<float> test, double peak) {
  check_pair("psnr", truth, test);
  if (!(peak > 0) || !std::isfinite(peak))
    throw InvalidArgument("psnr: peak must be finite and > 0, got " + std::to_string(peak));
  const double mse = sum_sq_diff(truth, test) / static_cast<double>(truth.pixels());
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(peak * peak / mse);
}

double roughness(ConstView<float> img) {
  check_one("roughness", img);
  double dh = 0, dv = 0, norm = 0;
  for (int y = 0; y < img.height; ++y) {
    const float* p = img.row(y);
    const float* u = y > 0 ? img.row(y - 1) : nullptr;
    for (int x = 0; x < img.width; ++x) {
      norm += std::fabs(static_cast<double>(p[x]));
      if (x > 0) dh += std::fabs(static_cast<double>(p[x]) - p[x - 1]);
      if (u) dv += std::fabs(static_cast<double>(p[x]) - u[x]);
    }
  }
  if (norm == 0) return 0;
  return (dh + dv) / norm;
}

double column_noise(ConstView<float> img) {
  check_one("column_noise", img);
  std::vector<double> means(static_cast<std::size_t>(img.width), 0.0);
  for (int y = 0; y < img.height; ++y) {
    const float* p = img.row(y);
    for (int x = 0; x < img.width; ++x) means[x] += p[x];
  }
  for (double& m : means) m /= img.height;
  return line_noise(means);
}

double row_noise(ConstView<float> img) {
  check_one("row_noise", img);
  std::vector<double> means(static_cast<std::size_t>(img.height), 0.0);
  for (int y = 0; y < img.height; ++y) {
    const float* p = img.row(y);
    double s = 0;
    for (int x = 0; x < img.width; ++x) s += p[x];
    means[y] = s / img.width;
  }
  return line_noise(means);
}

TemporalSharpness::TemporalSharpness(int width, int height) {
  if (width < 1 || height < 1)
    throw InvalidArgument("TemporalSharpness: frame size must be at least 1x1, got " +
                          std::to_string(width) + "x" + std::to_string(height));
  prev_ = Frame<float>(width, height);
  diff_ = Frame<float>(width, height);
  inner_ = Frame<float>(width, height);
  outer_ = Frame<float>(width, height);
}

double TemporalSharpness::next(ConstView<float> frame) {
  const int w = prev_.width(), h = prev_.height();
  if (frame.width != w || frame.height != h)
    throw InvalidArgument("temporal_sharpness: frames are " + std::to_string(w) + "x" +
                          std::to_string(h) + " but this one is " + std::to_string(frame.width) +
                          "x" + std::to_string(frame.height));
  double result = std::numeric_limits<double>::quiet_NaN();
  if (have_prev_) {
    for (int y = 0; y < h; ++y) {
      const float* c = frame.row(y);
      const float* p = prev_.view().row(y);
      float* d = diff_.view().row(y);
      for (int x = 0; x < w; ++x) d[x] = c[x] - p[x];
    }
    box_mean(diff_.view(), inner_.view(), kSharpInner);
    box_mean(diff_.view(), outer_.view(), kSharpOuter);
    // Clipped windows near the border are off-centre and would pass low frequencies: leave
    // that margin out when the frame has an interior.
    const bool interior = w >= 2 * kSharpOuter + 1 && h >= 2 * kSharpOuter + 1;
    const int m = interior ? kSharpOuter : 0;
    double s = 0;
    for (int y = m; y < h - m; ++y) {
      const float* a = inner_.view().row(y);
      const float* b = outer_.view().row(y);
      for (int x = m; x < w - m; ++x) {
        const double v = static_cast<double>(a[x]) - b[x];
        s += v * v;
      }
    }
    const double n = static_cast<double>(w - 2 * m) * (h - 2 * m);
    result = std::sqrt(s / n);
  }
  for (int y = 0; y < h; ++y) {
    const float* c = frame.row(y);
    std::copy(c, c + w, prev_.view().row(y));
  }
  have_prev_ = true;
  return result;
}

double SceneLeak::next(ConstView<float> raw, ConstView<float> corrected) {
  const int w = diff_.width(), h = diff_.height();
  if (raw.width != w || raw.height != h || corrected.width != w || corrected.height != h)
    throw InvalidArgument("SceneLeak: frames must be " + std::to_string(w) + "x" +
                          std::to_string(h) + ", got raw " + std::to_string(raw.width) + "x" +
                          std::to_string(raw.height) + " and corrected " +
                          std::to_string(corrected.width) + "x" + std::to_string(corrected.height));
  for (int y = 0; y < h; ++y) {
    const float* r = raw.row(y);
    const float* c = corrected.row(y);
    float* d = diff_.view().row(y);
    for (int x = 0; x < w; ++x) d[x] = c[x] - r[x];
  }
  return sharp_.next(diff_.view());
}

double temporal_sharpness(ConstView<float> prev, ConstView<float> cur) {
  check_pair("temporal_sharpness", prev, cur);
  TemporalSharpness t(prev.width, prev.height);
  t.next(prev);
  return t.next(cur);
}

namespace {

// The smoothed, destriped frame of static_scene(), over its interior, row-major into `out`.
void static_smooth(ConstView<float> img, std::vector<double>& out, int& w_out, int& h_out) {
  const int w = img.width, h = img.height;
  Frame<float> box(w, h);
  box_mean(img, box.view(), kStaticRadius);
  // Clipped windows near the border average fewer pixels: leave them out.
  const bool interior = w >= 2 * kStaticRadius + 1 && h >= 2 * kStaticRadius + 1;
  const int m = interior ? kStaticRadius : 0;
  w_out = w - 2 * m;
  h_out = h - 2 * m;
  out.assign(static_cast<std::size_t>(w_out) * h_out, 0.0);
  std::vector<double> col(static_cast<std::size_t>(w_out), 0.0),
      row(static_cast<std::size_t>(h_out), 0.0);
  double all = 0;
  for (int y = 0; y < h_out; ++y) {
    const float* a = box.view().row(y + m);
    for (int x = 0; x < w_out; ++x) {
      const double v = a[x + m];
      out[static_cast<std::size_t>(y) * w_out + x] = v;
      col[static_cast<std::size_t>(x)] += v;
      row[static_cast<std::size_t>(y)] += v;
      all += v;
    }
  }
  // Column and row stripes are fixed pattern, not scene: remove each line's mean.
  for (auto& c : col) c /= h_out;
  for (auto& r : row) r /= w_out;
  all /= static_cast<double>(w_out) * h_out;
  for (int y = 0; y < h_out; ++y)
    for (int x = 0; x < w_out; ++x)
      out[static_cast<std::size_t>(y) * w_out + x] +=
          all - col[static_cast<std::size_t>(x)] - row[static_cast<std::size_t>(y)];
}

}  // namespace

StaticScene static_scene(ConstView<float> raw_mean, ConstView<float> corrected_mean) {
  check_pair("static_scene", raw_mean, corrected_mean);
  std::vector<double> r, c;
  int w = 0, h = 0;
  static_smooth(raw_mean, r, w, h);
  static_smooth(corrected_mean, c, w, h);
  // Smoothing and destriping are linear, so the map's is the difference of the two.
  double rr = 0, cc = 0, dd = 0, dr = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double d = c[k] - r[k];
    rr += r[k] * r[k];
    cc += c[k] * c[k];
    dd += d * d;
    dr += d * r[k];
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  StaticScene s{kNaN, kNaN, kNaN};
  if (rr > 0) s.kept = std::sqrt(cc / rr);
  if (rr > 0) s.scene_loss = -dr / rr;
  if (rr > 0 && dd > 0) s.map_scene = -dr / std::sqrt(dd * rr);
  return s;
}

double sharpness_ratio(double corrected_sharpness, double raw_sharpness) {
  if (!std::isfinite(corrected_sharpness) || !std::isfinite(raw_sharpness) || raw_sharpness == 0)
    return std::numeric_limits<double>::quiet_NaN();
  return corrected_sharpness / raw_sharpness;
}

namespace {

using B = MetricBetter;
using N = MetricNeeds;
using R = MetricRole;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The metric table: one entry per FrameMetrics field, in its order.
const MetricSpec kMetrics[] = {
    {.name = "rmse",
     .unit = "DN",
     .better = B::lower,
     .needs = N::truth,
     .term = "RMSE",
     .role = R::truth_error,
     .meaning = "the error against the truth; 0 when identical",
     .computed = "sqrt((1/n) sum (t - c)^2) over the n pixels",
     .field = &FrameMetrics::rmse,
     .with_truth = [](ConstView<float> t, ConstView<float> c,
                      const MetricArgs&) { return rmse(t, c); },
     .label = "RMSE (DN)",
     .figure = "RMSE against the truth",
     .caption = "Root mean squared error of the raw and corrected frames against the truth, log "
                "scale (cf. the paper's Figs 3c, 6c).",
     .log_axis = true,
     .width = 10,
     .decimals = 3,
     .compare = "rmse",
     .compare_width = 10,
     .compare_decimals = 2,
     .demo = "RMSE",
     .demo_width = 12,
     .demo_decimals = 2},
    {.name = "rmse_paper",
     .unit = "DN",
     .better = B::lower,
     .needs = N::truth,
     .term = "eq. 8 RMSE",
     .meaning = "the paper's eq. 8 as printed; shrinks with the pixel count, so it compares "
                "only runs of one frame size",
     .computed = "(1/n) sqrt(sum (t - c)^2) = rmse / sqrt(n)",
     .field = &FrameMetrics::rmse_paper,
     .with_truth = [](ConstView<float> t, ConstView<float> c,
                      const MetricArgs&) { return rmse_paper(t, c); },
     .label = "RMSE eq. 8 (DN)",
     .log_axis = true,
     .width = 10,
     .decimals = 5,
     .in_compare = false},
    {.name = "q",
     .unit = "",
     .better = B::higher,
     .needs = N::truth,
     .term = "Q",
     .role = R::truth_match,
     .meaning = "the paper's eq. 9, in [-1, 1]; 1 iff identical to the truth",
     .computed = "Wang-Bovik Q with the whole frame's means, variances and covariance",
     .field = &FrameMetrics::q,
     .with_truth = [](ConstView<float> t, ConstView<float> c,
                      const MetricArgs&) { return q_index(t, c); },
     .label = "Q (eq. 9)",
     .figure = "Q index against the truth",
     .caption = "The paper's Q factor (eq. 9) of the raw and corrected frames against the "
                "truth; 1 is a perfect match (cf. Figs 3d, 6d).",
     .width = 8,
     .decimals = 5,
     .compare = "q",
     .compare_width = 8,
     .compare_decimals = 4,
     .demo = "Q",
     .demo_width = 10,
     .demo_decimals = 4},
    {.name = "uqi",
     .unit = "",
     .better = B::higher,
     .needs = N::truth,
     .term = "UQI",
     .meaning = "Wang & Bovik's universal quality index, in [-1, 1]; 1 iff identical",
     .computed = "Q on every 8x8 sliding window, averaged (NaN for a frame smaller than 8x8)",
     .field = &FrameMetrics::uqi,
     .with_truth =
         [](ConstView<float> t, ConstView<float> c, const MetricArgs& a) {
           return a.strict || std::min(c.width, c.height) >= a.window ? uqi(t, c, a.window) : kNaN;
         },
     .label = "UQI",
     .width = 8,
     .decimals = 5},
    {.name = "psnr",
     .unit = "dB",
     .better = B::higher,
     .needs = N::truth,
     .term = "PSNR",
     .meaning = "peak signal-to-noise ratio; +inf when identical",
     .computed = "10 log10(peak^2 / MSE), peak 2^bits - 1 of the reference's type by default",
     .field = &FrameMetrics::psnr,
     .with_truth = [](ConstView<float> t, ConstView<float> c,
                      const MetricArgs& a) { return psnr(t, c, a.peak); },
     .uses_peak = true,
     .label = "PSNR (dB)",
     .width = 8,
     .decimals = 2},
    {.name = "roughness",
     .unit = "",
     .better = B::lower,
     .needs = N::none,
     .term = "roughness",
     .role = R::texture,
     .meaning = "residual pattern and scene texture; 0 for a constant frame (falls with blur too)",
     .computed =
         "(‖h ∗ f‖₁ + ‖hᵀ ∗ f‖₁) / ‖f‖₁ with h = [1, −1]: first differences over the L1 norm",
     .field = &FrameMetrics::roughness,
     .alone = roughness,
     .label = "roughness",
     .figure = "Roughness (no truth)",
     .caption = "Roughness |h*f|_1 + |h^T*f|_1 over |f|_1 of the raw and corrected frames: "
                "lower is smoother (a truth-free measure).",
     .width = 10,
     .decimals = 5,
     .compare = "roughness",
     .compare_width = 10,
     .compare_decimals = 5,
     .demo = "rough",
     .demo_width = 11,
     .demo_decimals = 5},
    {.name = "colnoise",
     .unit = "DN",
     .better = B::lower,
     .needs = N::none,
     .term = "column noise",
     .role = R::stripes,
     .meaning = "residual vertical stripes (and the scene's own column structure)",
     .computed = "N-1 std of the column means minus their 9-column moving average",
     .field = &FrameMetrics::colnoise,
     .alone = column_noise,
     .label = "column noise (DN)",
     .figure = "Column noise (no truth)",
     .caption = "Standard deviation of the column means about their 9-column moving average: "
                "residual vertical stripes.",
     .log_axis = true,
     .width = 9,
     .decimals = 3,
     .compare = "colnoise",
     .compare_width = 9,
     .compare_decimals = 2},
    {.name = "rownoise",
     .unit = "DN",
     .better = B::lower,
     .needs = N::none,
     .term = "row noise",
     .meaning = "residual horizontal stripes (and the scene's own row structure)",
     .computed = "N-1 std of the row means minus their 9-row moving average",
     .field = &FrameMetrics::rownoise,
     .alone = row_noise,
     .label = "row noise (DN)",
     .figure = "Row noise (no truth)",
     .caption = "Standard deviation of the row means about their 9-row moving average: "
                "residual horizontal stripes.",
     .width = 9,
     .decimals = 3},
    {.name = "sharpness",
     .unit = "DN",
     .better = B::near_raw,
     .needs = N::none,
     .temporal = true,
     .term = "sharpness",
     .role = R::detail,
     .meaning = "frame-to-frame scene detail (the static pattern cancels); over the raw's: ~1 "
                "kept, < 1 blurred or burned in, > 1 flicker",
     .computed = "RMS of the 3x3-minus-17x17 box band-pass of the frame's difference from the "
                 "previous one",
     .field = &FrameMetrics::sharpness,
     .label = "sharpness (DN)",
     .figure = "sharpness: band-pass RMS of frame-to-frame differences (DN); below the raw's = "
               "blurred or burned in",
     .width = 9,
     .decimals = 3,
     .compare = "sharp",
     .compare_width = 9,
     .compare_decimals = 3},
    {.name = "scene_leak",
     .unit = "DN",
     .better = B::lower,
     .needs = N::raw,
     .temporal = true,
     .term = "scene leak",
     .role = R::leak,
     .meaning = "how much the correction follows the scene; over the raw's sharpness: ~0 it "
                "learned only the static pattern, larger = blur or burn-in",
     .computed = "sharpness of the correction (corrected - raw)",
     .field = &FrameMetrics::scene_leak,
     .label = "scene leak",
     .width = 9,
     .decimals = 3,
     .compare = "leak",
     .compare_width = 9,
     .compare_decimals = 3,
     .over = "sharpness"},
};

// Every metric NaN: what is not computed stays so.
FrameMetrics no_metrics() {
  FrameMetrics m{};
  for (const MetricSpec& s : kMetrics) m.*s.field = kNaN;
  return m;
}

}  // namespace

std::span<const MetricSpec> metric_table() { return kMetrics; }

const MetricSpec& metric_of_role(MetricRole r) {
  for (const MetricSpec& s : kMetrics)
    if (r != MetricRole::none && s.role == r) return s;
  throw InvalidArgument("metric_of_role: no metric has role " +
                        std::to_string(static_cast<int>(r)));
}

const MetricSpec* find_metric(std::string_view name) {
  for (const MetricSpec& s : kMetrics)
    if (name == s.name) return &s;
  return nullptr;
}

FrameMetrics frame_metrics(const ConstView<float>* truth, ConstView<float> test, double peak) {
  FrameMetrics m = no_metrics();
  if (truth)
    check_pair("frame_metrics", *truth, test);
  else
    check_one("frame_metrics", test);
  const MetricArgs args{peak, 8, false};
  for (const MetricSpec& s : kMetrics) {
    if (s.with_truth && truth) m.*s.field = s.with_truth(*truth, test, args);
    if (s.alone) m.*s.field = s.alone(test);
  }
  return m;
}

FrameMetrics SequenceMetrics::next(const ConstView<float>* truth, ConstView<float> test,
                                   double peak, const ConstView<float>* raw) {
  FrameMetrics m = frame_metrics(truth, test, peak);
  m.sharpness = sharp_.next(test);
  if (raw) {
    if (!leak_) leak_.emplace(w_, h_);
    m.scene_leak = leak_->next(*raw, test);
  }
  return m;
}

FrameMetrics SequenceMetrics::next_temporal(ConstView<float> test) {
  FrameMetrics m = no_metrics();
  m.sharpness = sharp_.next(test);
  return m;
}

}  // namespace irnuc
