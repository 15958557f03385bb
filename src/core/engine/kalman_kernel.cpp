// SPDX-License-Identifier: Apache-2.0
// Scalar reference kernels of the Kalman family (the window-sum engine at one lane, eqs 5–7,
// output) and the per-worker scratch shared with the SIMD kernels.
#include "engine/kalman_kernel.hpp"
#include "framework/pixel_dispatch.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <type_traits>

#include <hwy/highway.h>

#include "engine/kalman_rows-inl.hpp"
#include "engine/window_sums-inl.hpp"
#include "engine/window_sums.hpp"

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
using OneLane = wsum::WindowColumns<hn::CappedTag<typename wsum::AccOf<In>::type, 1>>;
using OneLaneSquares = wsum::SquareColumns<hn::CappedTag<double, 1>>;

}  // namespace

void window_sums_scalar(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                        double* sq) noexcept {
  with_input(in, [&](auto v) {
    using D = hn::CappedTag<
        typename wsum::AccOf<std::remove_const_t<std::remove_pointer_t<decltype(v.data)>>>::type,
        1>;
    wsum::ClippedSums<D, hn::CappedTag<double, 1>>(v, r, y0, y1, ws, sum, sq);
  });
}

namespace {

// T of row y over the paper's clipped window: float(sum / count), count = rows · columns.
template <class Columns>
void clipped_mean_row(const Columns& e, int w, int rows, const double* cols, float* t) {
  const int r = e.r;
  for (int x = 0; x < w; ++x)
    t[x] = static_cast<float>(e.Sum(std::max(0, x - r), std::min(w - 1, x + r)) / (rows * cols[x]));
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
    e.Advance(in, clipped, y, y0);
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
    e.Advance(in, clipped, y, y0);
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
  OneLaneSquares e2(ws, r_win);
  float* t_row = ws.t_row();
  float* r_row = ws.r_row();
  const float rr = c.r;
  const hn::CappedTag<float, 1> d1;
  rowloop::StagedRows<hn::CappedTag<float, 1>> stage(d1, c);
  for (int y = y0; y < y1; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    if (sums) {
      e.Advance(in, rows_of, y, y0);
      if (edge) e2.Advance(in, rows_of, y, y0);
      const double rows = win.yhi[y] - win.ylo[y] + 1;
      for (int x = 0; x < w; ++x) {
        const int xa = win.xlo[x], xb = win.xhi[x];
        const double sum = e.Sum(xa, xb);
        const double cnt = win.cols[x] * rows;
        t_row[x] = static_cast<float>(sum / cnt);
        if (edge) {
          // Scene structure inside the window is error of T as an irradiance estimate: it
          // enters as observation noise on top of the pattern's own spread s².
          // var = (cnt·Σy² − (Σy)²)/cnt²: the numerator is exact for integer samples.
          const double num = cnt * e2.Sum(xa, xb) - sum * sum;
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
  with_input(in, [&](auto v) { local_mean_t(v, out, radius, y0, y1, ws); });
}

void kalman_band_scalar(AnyConstView in, FrameView<float> out, const KalmanPlanes& s,
                        const KalmanConsts& c, int y0, int y1, KalmanWorkspace& ws,
                        KalmanRowSums* row_sums) noexcept {
  with_input(in, [&](auto v) { kalman_band_t(v, out, s, c, y0, y1, ws, row_sums); });
}

}  // namespace irnuc::detail

namespace irnuc::detail {

void staged_band_scalar(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                        const StagedPlanes& s, const StagedConsts& c, int y0, int y1,
                        KalmanWorkspace& ws, StagedRowSums* row_sums) noexcept {
  with_input(in, [&](auto v) { staged_band_t(v, obs, out, s, c, y0, y1, ws, row_sums); });
}

}  // namespace irnuc::detail
