// SPDX-License-Identifier: Apache-2.0
// The banded run of the staged Kalman kernel and the destriping post stage.
#include "engine/kalman_staged.hpp"

#include <algorithm>
#include <cmath>

#include "engine/kalman_rules.hpp"

namespace irnuc::detail {

void StagedState::allocate(int width, int height) {
  for (Frame<float>* f : {&a, &b, &paa, &pab, &pbb, &yref, &tref}) *f = Frame<float>(width, height);
  fill_unstarted_gain(a);
  destriper = std::make_unique<Destriper>(width, height);
}

void StagedMethodBase::allocate(int width, int height, int radius, int border_radius, bool squares,
                                int threads, bool column_sums) {
  state.allocate(width, height);
  y = Frame<float>(width, height);
  tmp = Frame<float>(width, height);
  colsum.assign(static_cast<std::size_t>(width), 0.0);
  win = WindowBounds(width, height, radius, border_radius);
  runner = std::make_unique<StagedRunner>(width, height, radius, squares, threads, column_sums);
}

Frame0Scale StagedMethodBase::frame0(AnyConstView in, int r) noexcept {
  to_float(in, y.view());
  return frame0_scale(y.data(), tmp.data(), tmp.data(), colsum.data(), in.width, in.height, r);
}

double StagedMethodBase::sigma_t(AnyConstView in) noexcept {
  to_float(in, y.view());
  return temporal_sigma(y.data(), state.yref.data(), in.width, in.height, tmp.data());
}

StagedRunner::StagedRunner(int width, int height, int radius, bool squares, int threads,
                           bool column_sums)
    : width_(width), height_(height) {
  const int n = worker_threads(threads);
  bands_ = row_bands(height, n, radius);
  if (column_sums) {
    // Independent of the threads, so that sums over the bands are reproducible.
    const int min_rows = std::max(16, 2 * radius + 1);
    bands_ = std::max(1, std::min(std::clamp(height / min_rows, 1, 8), height));
    cols_.assign(static_cast<std::size_t>(bands_) * width, 0.0);
  }
  for (int i = 0; i < n; ++i) ws_.emplace_back(width, radius, squares);
  rows_.assign(static_cast<std::size_t>(height), {});
  if (n > 1) pool_ = std::make_unique<ThreadPool>(n);
}

StagedRunner::~StagedRunner() = default;

StagedTotals StagedRunner::run(AnyConstView in, ConstView<float> obs, FrameView<float> out,
                               const StagedPlanes& s, const StagedConsts& c) noexcept {
  StagedRowSums* rs = rows_.data();
  StagedConsts cc = c;
  cc.column_sums = !cols_.empty();
  auto band = [&](int b, int who) noexcept {
    const int y0 = static_cast<int>(static_cast<long long>(b) * height_ / bands_);
    const int y1 = static_cast<int>(static_cast<long long>(b + 1) * height_ / bands_);
    KalmanWorkspace& ws = ws_[static_cast<std::size_t>(who)];
    staged_band(in, obs, out, s, cc, y0, y1, ws, rs);
    if (cc.column_sums)
      std::copy_n(ws.col_out(), width_, cols_.data() + static_cast<std::size_t>(b) * width_);
  };
  if (!pool_ && !cc.column_sums) {
    staged_band(in, obs, out, s, cc, 0, height_, ws_[0], rs);
  } else if (!pool_) {
    for (int b = 0; b < bands_; ++b) band(b, 0);
  } else {
    pool_->run(bands_, band);
  }
  StagedTotals t;
  for (int y = 0; y < height_; ++y) {
    add_filter_sums(t, rs[y]);
    t.updated += rs[y].updated;
    t.y_lo = std::min(t.y_lo, rs[y].y_lo);
    t.y_hi = std::max(t.y_hi, rs[y].y_hi);
  }
  return t;
}

namespace {

// One destriping step on a line profile: S ← S + rate·HP(M − S), HP(v)_i = v_i − mean of v over
// [i−4, i+4] clipped to the line (the column-noise metric's detrending), then S is made zero-mean
// so the stage never shifts the global level. pre has n + 1 entries.
void destripe_step(std::vector<double>& s, std::vector<double>& mv, std::vector<double>& pre,
                   double rate) noexcept {
  const int n = static_cast<int>(s.size());
  pre[0] = 0;
  for (int i = 0; i < n; ++i) {
    mv[i] -= s[i];
    pre[i + 1] = pre[i] + mv[i];
  }
  double mean = 0;
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - 4), hi = std::min(n - 1, i + 4);
    s[i] += rate * (mv[i] - (pre[hi + 1] - pre[lo]) / (hi - lo + 1));
    mean += s[i];
  }
  mean /= n;
  for (int i = 0; i < n; ++i) s[i] -= mean;
}

// v as double, 0 when v is not finite (v − v is 0 exactly for finite v): vectorisable.
inline double finite_or_zero(float v) noexcept {
  const double d = static_cast<double>(v);
  return d - d == 0.0 ? d : 0.0;
}

}  // namespace

Destriper::Destriper(int width, int height)
    : scol_(static_cast<std::size_t>(width), 0.0),
      srow_(static_cast<std::size_t>(height), 0.0),
      mcol_(scol_.size(), 0.0),
      mrow_(srow_.size(), 0.0),
      pre_(static_cast<std::size_t>(std::max(width, height)) + 1, 0.0),
      scol_f_(scol_.size(), 0.0f) {}

void Destriper::reset() noexcept {
  std::fill(scol_.begin(), scol_.end(), 0.0);
  std::fill(srow_.begin(), srow_.end(), 0.0);
}

void Destriper::apply(FrameView<float> out, double f, bool learn, double rate, bool rows,
                      StagedRunner& runner, float lo, float hi, const StagedRowSums* row_sums,
                      const double* col_partials, int parts) noexcept {
  const int w = out.width, h = out.height;
  if (learn && f > 0.05) {
    // Column sums over the rows in order, split by columns; row means split by rows.
    if (col_partials) {
      for (int x = 0; x < w; ++x) {
        double sum = 0;
        for (int b = 0; b < parts; ++b) sum += col_partials[static_cast<std::size_t>(b) * w + x];
        mcol_[static_cast<std::size_t>(x)] = sum / h;
      }
    } else
      runner.for_parts(w, [&](int x0, int x1) noexcept {
        double* __restrict mc = mcol_.data();
        for (int x = x0; x < x1; ++x) mc[x] = 0.0;
        for (int yy = 0; yy < h; ++yy) {
          const float* __restrict o = out.row(yy);
          for (int x = x0; x < x1; ++x) mc[x] += finite_or_zero(o[x]);
        }
        for (int x = x0; x < x1; ++x) mcol_[static_cast<std::size_t>(x)] /= h;
      });
    if (rows && row_sums) {
      for (int yy = 0; yy < h; ++yy) mrow_[static_cast<std::size_t>(yy)] = row_sums[yy].out_sum / w;
    } else if (rows) {
      runner.for_parts(h, [&](int y0, int y1) noexcept {
        for (int yy = y0; yy < y1; ++yy) {
          const float* o = out.row(yy);
          double rs = 0;
          for (int x = 0; x < w; ++x) rs += finite_or_zero(o[x]);
          mrow_[static_cast<std::size_t>(yy)] = rs / w;
        }
      });
    }
    // A recursive mean whose step is weighted by the motion seen in this frame. Noise alone
    // opens the gate on a few per cent of the pixels of a still scene: that share counts as no
    // motion.
    const double step = rate * std::clamp((f - 0.05) / 0.95, 0.0, 1.0);
    destripe_step(scol_, mcol_, pre_, step);
    if (rows) destripe_step(srow_, mrow_, pre_, step);
  }
  for (int x = 0; x < w; ++x)
    scol_f_[static_cast<std::size_t>(x)] = static_cast<float>(scol_[static_cast<std::size_t>(x)]);
  runner.for_parts(h, [&](int y0, int y1) noexcept {
    const float* __restrict sc = scol_f_.data();
    for (int yy = y0; yy < y1; ++yy) {
      float* __restrict o = out.row(yy);
      const float sr = rows ? static_cast<float>(srow_[static_cast<std::size_t>(yy)]) : 0.0f;
      for (int x = 0; x < w; ++x) {
        const float v = o[x] - (sc[x] + sr);
        o[x] = std::min(std::max(v, lo), hi);
      }
    }
  });
}

}  // namespace irnuc::detail
