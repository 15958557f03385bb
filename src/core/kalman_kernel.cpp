// SPDX-License-Identifier: Apache-2.0
// Scalar reference kernels of the Kalman family (the window-sum engine at one lane, eqs 5–7,
// output) and the per-worker scratch shared with the SIMD kernels.
#include "kalman_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <type_traits>

#include <hwy/highway.h>

#include "kalman_rows-inl.hpp"
#include "window_sums-inl.hpp"
#include "window_sums.hpp"

namespace irnuc::detail {

namespace rowloop = HWY_NAMESPACE::rowloop;

namespace {

// Slack past every scratch row: the SIMD kernel's last (partial) vector may read up to one
// vector beyond the row, and no target has more than 64 lanes of 32 bits.
constexpr std::size_t kSlack = 64;

std::size_t round64(std::size_t bytes) { return (bytes + 63) / 64 * 64; }

}  // namespace

void KalmanWorkspace::Free::operator()(void* p) const noexcept {
  ::operator delete (p, std::align_val_t{64});
}

WindowBounds::WindowBounds(int width, int height, int r, int keep) : radius(r) {
  auto line = [r, keep](int n, std::vector<int>& lo, std::vector<int>& hi,
                        std::vector<float>& inv) {
    lo.resize(static_cast<std::size_t>(n));
    hi.resize(static_cast<std::size_t>(n));
    inv.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int d = std::min(i, n - 1 - i);
      const int h = std::min(r, std::max(d, keep));
      lo[static_cast<std::size_t>(i)] = std::max(0, i - h);
      hi[static_cast<std::size_t>(i)] = std::min(n - 1, i + h);
      inv[static_cast<std::size_t>(i)] = 1.0f / std::sqrt(static_cast<float>(hi[i] - lo[i] + 1));
    }
  };
  line(width, xlo, xhi, inv_sqrt_w);
  line(height, ylo, yhi, inv_sqrt_h);
  cols.resize(static_cast<std::size_t>(width));
  for (int x = 0; x < width; ++x) cols[static_cast<std::size_t>(x)] = xhi[x] - xlo[x] + 1;
}

KalmanWorkspace::KalmanWorkspace(int width, int radius, bool squares)
    : width_(width), radius_(radius) {
  const std::size_t w = static_cast<std::size_t>(std::max(width, 0));
  const std::size_t npre = w + 2 * static_cast<std::size_t>(radius) + 1 + kSlack;
  const std::size_t nrow = w + kSlack;
  const std::size_t b_ci = round64(nrow * sizeof(std::int32_t));
  const std::size_t b_cd = round64(nrow * sizeof(double));
  const std::size_t b_pi = round64(npre * sizeof(std::uint32_t));
  const std::size_t b_pd = round64(npre * sizeof(double));
  const std::size_t b_t = round64(nrow * sizeof(float));
  const std::size_t b_c = round64(nrow * sizeof(double));
  const std::size_t b_cf = round64(nrow * sizeof(float));
  const std::size_t b_sq = squares ? b_cd + b_pd : 0;
  const std::size_t b_r = b_t;
  const std::size_t total = b_ci + b_cd + b_pi + b_pd + b_t + b_c + b_cf + b_sq + b_r + b_cd;
  auto* base = static_cast<unsigned char*>(::operator new (total, std::align_val_t{64}));
  mem_.reset(base);
  std::fill(base, base + total, static_cast<unsigned char>(0));
  colsum_i_ = reinterpret_cast<std::int32_t*>(base);
  colsum_d_ = reinterpret_cast<double*>(base + b_ci);
  prefix_i_ = reinterpret_cast<std::uint32_t*>(base + b_ci + b_cd);
  prefix_d_ = reinterpret_cast<double*>(base + b_ci + b_cd + b_pi);
  t_row_ = reinterpret_cast<float*>(base + b_ci + b_cd + b_pi + b_pd);
  cols_ = reinterpret_cast<double*>(base + b_ci + b_cd + b_pi + b_pd + b_t);
  cols_f_ = reinterpret_cast<float*>(base + b_ci + b_cd + b_pi + b_pd + b_t + b_c);
  unsigned char* more = base + b_ci + b_cd + b_pi + b_pd + b_t + b_c + b_cf;
  r_row_ = reinterpret_cast<float*>(more);
  col_out_ = reinterpret_cast<double*>(more + b_r + b_sq);
  if (squares) {
    colsum_sq_ = reinterpret_cast<double*>(more + b_r);
    prefix_sq_ = reinterpret_cast<double*>(more + b_r + b_cd);
  }
  for (std::size_t x = 0; x < nrow; ++x) {
    const int xi = static_cast<int>(x);
    const int n = xi < width ? std::min(width - 1, xi + radius) - std::max(0, xi - radius) + 1 : 1;
    cols_[x] = n;
    cols_f_[x] = static_cast<float>(n);
  }
}

namespace {

namespace hn = hwy::HWY_NAMESPACE;
namespace wsum = HWY_NAMESPACE::wsum;

// The scalar reference runs the window-sum engine of the SIMD kernels at one lane: the same
// column sums, and a sequential prefix.
template <class In>
struct OneLane {
  using TA = typename wsum::AccOf<In>::type;
  using D = hn::CappedTag<TA, 1>;
  D d;
  wsum::PrefixTables<D> tab{d};
  TA* col;
  TA* prefix;
  int r;
  OneLane(KalmanWorkspace& ws, int radius) : r(radius) {
    if constexpr (std::is_same_v<TA, double>) {
      col = ws.colsum_d();
      prefix = ws.prefix_d();
    } else {
      col = reinterpret_cast<TA*>(ws.colsum_i());
      prefix = ws.prefix_i();
    }
    std::fill(prefix, prefix + r + 1, TA{0});  // left of the image: empty window part
  }
  template <class Rows>
  void advance(ConstView<In> in, const Rows& rows, int y, int y0) {
    wsum::AdvanceWindow<true>(d, in, rows, r, y, y0, col, prefix, tab);
  }
  double sum(int lo, int hi) const { return wsum::WindowSum(prefix, lo, hi, r); }
};

}  // namespace

// The engine alone over rows [y0, y1), at one lane.
template <class In>
void window_sums_t(ConstView<In> in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                   double* sq) noexcept {
  OneLane<In> e(ws, r);
  const hn::CappedTag<double, 1> d1;
  const wsum::PrefixTables<hn::CappedTag<double, 1> > tab2(d1);
  const wsum::ClippedRows rows{r, in.height};
  const int w = in.width;
  if (sq) std::fill(ws.prefix_sq(), ws.prefix_sq() + r + 1, 0.0);
  for (int y = y0; y < y1; ++y) {
    e.advance(in, rows, y, y0);
    if (sq)
      wsum::AdvanceSquares<true>(d1, in, rows, r, y, y0, ws.colsum_sq(), ws.prefix_sq(), tab2);
    for (int x = 0; x < w; ++x) {
      const int lo = std::max(0, x - r), hi = std::min(w - 1, x + r);
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      sum[i] = e.sum(lo, hi);
      if (sq) sq[i] = wsum::WindowSum(ws.prefix_sq(), lo, hi, r);
    }
  }
}

void window_sums_scalar(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                        double* sq) noexcept {
  switch (in.type) {
    case PixelType::u8: window_sums_t(in.as<std::uint8_t>(), r, y0, y1, ws, sum, sq); break;
    case PixelType::u16: window_sums_t(in.as<std::uint16_t>(), r, y0, y1, ws, sum, sq); break;
    case PixelType::f32: window_sums_t(in.as<float>(), r, y0, y1, ws, sum, sq); break;
  }
}

namespace {

// T of row y over the paper's clipped window: float(sum / count), count = rows · columns.
template <class In>
void clipped_mean_row(const OneLane<In>& e, int w, int rows, const double* cols, float* t) {
  const int r = e.r;
  for (int x = 0; x < w; ++x)
    t[x] = static_cast<float>(e.sum(std::max(0, x - r), std::min(w - 1, x + r)) / (rows * cols[x]));
}

// Running vertical sums make T independent of the mask size; integer sums keep it exact.
template <class In>
void kalman_band_t(ConstView<In> in, FrameView<float> out, const KalmanPlanes& s,
                   const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                   KalmanRowSums* row_sums) noexcept {
  if (y0 >= y1) return;
  const int w = in.width, h = in.height, r = c.radius;
  const wsum::ClippedRows clipped{r, h};
  OneLane<In> e(ws, r);
  float* t_row = ws.t_row();
  const hn::CappedTag<float, 1> d1;
  rowloop::PlainStage<hn::CappedTag<float, 1>, rowloop::TFromPlane> stage(d1, c, {});
  for (int y = y0; y < y1; ++y) {
    e.advance(in, clipped, y, y0);
    clipped_mean_row(e, w, clipped.hi(y) - clipped.lo(y) + 1, ws.cols(), t_row);
    rowloop::PlainRow(d1, in.row(y), out.row(y), s, static_cast<std::size_t>(y) * w, w, t_row,
                      stage, row_sums[y]);
  }
}

template <class In>
void local_mean_t(ConstView<In> in, FrameView<float> out, int r, int y0, int y1,
                  KalmanWorkspace& ws) noexcept {
  if (y0 >= y1) return;
  const wsum::ClippedRows clipped{r, in.height};
  OneLane<In> e(ws, r);
  for (int y = y0; y < y1; ++y) {
    e.advance(in, clipped, y, y0);
    clipped_mean_row(e, in.width, clipped.hi(y) - clipped.lo(y) + 1, ws.cols(), out.row(y));
  }
}

template <class In>
void staged_band_t(ConstView<In> in, ConstView<float> obs, FrameView<float> out,
                   const StagedPlanes& s, const StagedConsts& c, int y0, int y1,
                   KalmanWorkspace& ws, StagedRowSums* row_sums) noexcept {
  if (y0 >= y1) return;
  const WindowBounds& win = *c.win;
  const int w = in.width, r_win = win.radius;
  const wsum::TableRows rows_of{win.ylo.data(), win.yhi.data()};
  OneLane<In> e(ws, r_win);
  const bool edge = c.edge > 0, ext = s.t_ext != nullptr, sums = !ext || edge;
  const hn::CappedTag<double, 1> dd1;
  const wsum::PrefixTables<hn::CappedTag<double, 1> > tab2(dd1);
  double* col2 = ws.colsum_sq();
  double* pre2 = ws.prefix_sq();
  if (edge) std::fill(pre2, pre2 + r_win + 1, 0.0);
  float* t_row = ws.t_row();
  float* r_row = ws.r_row();
  const float rr = c.r;
  const hn::CappedTag<float, 1> d1;
  rowloop::StagedRows<hn::CappedTag<float, 1> > stage(d1, c);
  for (int y = y0; y < y1; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    if (sums) {
      e.advance(in, rows_of, y, y0);
      if (edge) wsum::AdvanceSquares<true>(dd1, in, rows_of, r_win, y, y0, col2, pre2, tab2);
      const double rows = win.yhi[y] - win.ylo[y] + 1;
      for (int x = 0; x < w; ++x) {
        const int xa = win.xlo[x], xb = win.xhi[x];
        const double sum = e.sum(xa, xb);
        const double cnt = win.cols[x] * rows;
        t_row[x] = static_cast<float>(sum / cnt);
        if (edge) {
          // Scene structure inside the window is error of T as an irradiance estimate: it
          // enters as observation noise on top of the pattern's own spread s².
          // var = (cnt·Σy² − (Σy)²)/cnt²: the numerator is exact for integer samples.
          const double num = cnt * wsum::WindowSum(pre2, xa, xb, r_win) - sum * sum;
          const double excess = num * (1.0 / (cnt * cnt)) - static_cast<double>(c.s2);
          r_row[x] = excess > 0 ? static_cast<float>(rr + c.edge * excess) : rr;
        }
      }
    }
    if (ext) std::copy_n(s.t_ext + base, w, t_row);
    stage.Row(d1, in.row(y), obs.data ? obs.row(y) : nullptr, out.row(y), s, base, w, t_row,
              edge ? r_row : nullptr, win.inv_sqrt_w.data(), win.inv_sqrt_h[y], row_sums[y]);
    const float* orow = out.row(y);
    if (c.column_sums) {
      double* co = ws.col_out();
      if (y == y0) std::fill(co, co + w, 0.0);
      for (int x = 0; x < w; ++x) co[x] += orow[x];
    }
  }
}

}  // namespace

void kalman_local_mean_scalar(AnyConstView in, FrameView<float> out, int radius, int y0, int y1,
                              KalmanWorkspace& ws) noexcept {
  switch (in.type) {
    case PixelType::u8: local_mean_t(in.as<std::uint8_t>(), out, radius, y0, y1, ws); break;
    case PixelType::u16: local_mean_t(in.as<std::uint16_t>(), out, radius, y0, y1, ws); break;
    case PixelType::f32: local_mean_t(in.as<float>(), out, radius, y0, y1, ws); break;
  }
}

void kalman_band_scalar(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                        const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                        KalmanRowSums* row_sums) noexcept {
  switch (in.type) {
    case PixelType::u8:
      kalman_band_t(in.as<std::uint8_t>(), out, s, c, y0, y1, ws, row_sums);
      break;
    case PixelType::u16:
      kalman_band_t(in.as<std::uint16_t>(), out, s, c, y0, y1, ws, row_sums);
      break;
    case PixelType::f32: kalman_band_t(in.as<float>(), out, s, c, y0, y1, ws, row_sums); break;
  }
}

}  // namespace irnuc::detail

namespace irnuc::detail {

void staged_band_scalar(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                        const StagedPlanes& s, const StagedConsts& c, int y0, int y1,
                        KalmanWorkspace& ws, StagedRowSums* row_sums) noexcept {
  switch (in.type) {
    case PixelType::u8:
      staged_band_t(in.as<std::uint8_t>(), obs, out, s, c, y0, y1, ws, row_sums);
      break;
    case PixelType::u16:
      staged_band_t(in.as<std::uint16_t>(), obs, out, s, c, y0, y1, ws, row_sums);
      break;
    case PixelType::f32: staged_band_t(in.as<float>(), obs, out, s, c, y0, y1, ws, row_sums); break;
  }
}

}  // namespace irnuc::detail
