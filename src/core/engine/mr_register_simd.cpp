// SPDX-License-Identifier: Apache-2.0
// Highway kernels of the translation registration's per-pixel sums, for every x86 target,
// picked at run time. The integer costs' sums stay one chain of additions in their scalar loop's
// order, the Gauss-Newton sums run in a fixed number of chains whatever the lane count (a pixel
// left out adds +0, which leaves unchanged a sum that starts at +0 and so is never −0), so the
// results are the same on every target.
#include "engine/mr_register_simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/mr_register_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Shifts are lanes: lane k of a vector holds shift ix0 + k, whose pixel x + ix0 + k of the row
// is one contiguous load away. A lane outside its shift's interior adds +0.
void IntegerCostsSimd(const float* HWY_RESTRICT p, const float* HWY_RESTRICT c, int w, int h,
                      int gx, int iy, int m, double* HWY_RESTRICT cost) {
  constexpr int kShifts = 7;
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const double inf = std::numeric_limits<double>::infinity();
  const int y0 = std::max(m, m - iy), y1 = std::min(h - m, h - m - iy);
  int x0[kShifts], x1[kShifts];
  bool ok[kShifts];
  for (int k = 0; k < kShifts; ++k) {
    const int ix = gx - 3 + k;
    x0[k] = std::max(m, m - ix);
    x1[k] = std::min(w - m, w - m - ix);
    ok[k] = x1[k] - x0[k] >= 4 && y1 - y0 >= 4;
    cost[k] = inf;
  }
  auto scalar = [&](int k) {
    const int ix = gx - 3 + k;
    double s = 0;
    for (int y = y0; y < y1; ++y) {
      const float* cr = c + static_cast<std::size_t>(y) * w;
      const float* pr = p + static_cast<std::size_t>(y + iy) * w + ix;
      for (int x = x0[k]; x < x1[k]; ++x) s += std::fabs(static_cast<double>(cr[x]) - pr[x]);
    }
    cost[k] = s / (static_cast<double>(x1[k] - x0[k]) * (y1 - y0));
  };
  HWY_ALIGN double lo[HWY_MAX_BYTES / sizeof(double)], hi[HWY_MAX_BYTES / sizeof(double)];
  HWY_ALIGN double sums[HWY_MAX_BYTES / sizeof(double)];
  for (int k0 = 0; k0 < kShifts; k0 += N) {
    int ux0 = w, ux1 = 0;
    for (int j = 0; j < N; ++j) {
      const int k = k0 + j;
      const bool use = k < kShifts && ok[k];
      lo[j] = use ? x0[k] : 0.0;
      hi[j] = use ? x1[k] : 0.0;
      if (use) {
        ux0 = std::min(ux0, x0[k]);
        ux1 = std::max(ux1, x1[k]);
      }
    }
    if (ux0 >= ux1) continue;
    const int ix0 = gx - 3 + k0;
    // Every lane's read in the plane, or the lanes one by one.
    const long long first = static_cast<long long>(y0 + iy) * w + ux0 + ix0;
    const long long last = static_cast<long long>(y1 - 1 + iy) * w + ux1 - 1 + ix0 + N - 1;
    if (first < 0 || last >= static_cast<long long>(w) * h) {
      for (int j = 0; j < N && k0 + j < kShifts; ++j)
        if (ok[k0 + j]) scalar(k0 + j);
      continue;
    }
    const auto vlo = hn::Load(dd, lo), vhi = hn::Load(dd, hi);
    auto acc = hn::Zero(dd);
    for (int y = y0; y < y1; ++y) {
      const float* cr = c + static_cast<std::size_t>(y) * w;
      const float* pr = p + static_cast<std::ptrdiff_t>(y + iy) * w + ix0;
      for (int x = ux0; x < ux1; ++x) {
        const auto xv = hn::Set(dd, static_cast<double>(x));
        const auto in = hn::And(hn::Ge(xv, vlo), hn::Lt(xv, vhi));
        const auto d = hn::Abs(hn::Sub(hn::Set(dd, static_cast<double>(cr[x])),
                                       hn::PromoteTo(dd, hn::LoadU(df, pr + x))));
        acc = hn::Add(acc, hn::IfThenElseZero(in, d));
      }
    }
    hn::Store(acc, dd, sums);
    for (int j = 0; j < N && k0 + j < kShifts; ++j) {
      const int k = k0 + j;
      if (ok[k]) cost[k] = sums[j] / (static_cast<double>(x1[k] - x0[k]) * (y1 - y0));
    }
  }
}

// Each sum runs in kChains chains: chain j takes the pixels x − gx0 ≡ j (mod kChains), a group
// of kChains pixels at a time in vectors of N ≤ kChains lanes (kChains/N of them). A row whose
// width leaves a remainder first folds the vectors into per-chain totals, then adds its last
// pixels to their chains one by one; the chains combine in one fixed tree at the end. So every
// target (the scalar one too) adds the same numbers in the same order, and a target with 8
// doubles does one vector addition per sum and 8 pixels.
constexpr int kChains = 8;

void LkSumsSimd(const float* HWY_RESTRICT p, const float* HWY_RESTRICT c, int w, int gx0, int gx1,
                int gy0, int gy1, int nx, int ny, const double* HWY_RESTRICT wt, double clip,
                double* HWY_RESTRICT s, long long& used) {
  const hn::CappedTag<double, kChains> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const int V = kChains / N;  // vectors a group
  const double w00 = wt[0], w10 = wt[1], w01 = wt[2], w11 = wt[3];
  const auto v00 = hn::Set(dd, w00), v10 = hn::Set(dd, w10), v01 = hn::Set(dd, w01),
             v11 = hn::Set(dd, w11), half = hn::Set(dd, 0.5), vclip = hn::Set(dd, clip);
  using Vec = hn::Vec<decltype(dd)>;
  Vec acc[6][kChains];  // sum k, chains v·N .. v·N + N − 1 in acc[k][v]
  for (auto& row : acc)
    for (int v = 0; v < V; ++v) row[v] = hn::Zero(dd);
  double total[6][kChains] = {};
  HWY_ALIGN double lanes[kChains];
  auto fold = [&] {
    for (int k = 0; k < 6; ++k)
      for (int v = 0; v < V; ++v) {
        hn::Store(acc[k][v], dd, lanes);
        for (int j = 0; j < N; ++j) total[k][v * N + j] += lanes[j];
        acc[k][v] = hn::Zero(dd);
      }
  };
  long long n = 0;
  auto load = [&](const float* q) { return hn::PromoteTo(dd, hn::LoadU(df, q)); };
  for (int y = gy0; y < gy1; ++y) {
    const float* cr = c + static_cast<std::size_t>(y) * w;
    const float* pr = p + static_cast<std::ptrdiff_t>(y + ny) * w + nx;
    int x = gx0;
    for (; x + kChains <= gx1; x += kChains) {
      for (int v = 0; v < V; ++v) {
        const int xv = x + v * N;
        const auto pw =
            hn::Add(hn::Add(hn::Add(hn::Mul(v00, load(pr + xv)), hn::Mul(v10, load(pr + xv + 1))),
                            hn::Mul(v01, load(pr + xv + w))),
                    hn::Mul(v11, load(pr + xv + w + 1)));
        const auto res = hn::Sub(load(cr + xv), pw);
        const auto keep = hn::Not(hn::Gt(hn::Abs(res), vclip));
        const auto gx = hn::Mul(half, hn::Sub(load(cr + xv + 1), load(cr + xv - 1)));
        const auto gy = hn::Mul(half, hn::Sub(load(cr + xv + w), load(cr + xv - w)));
        acc[0][v] = hn::Add(acc[0][v], hn::IfThenElseZero(keep, hn::Mul(gx, gx)));
        acc[1][v] = hn::Add(acc[1][v], hn::IfThenElseZero(keep, hn::Mul(gx, gy)));
        acc[2][v] = hn::Add(acc[2][v], hn::IfThenElseZero(keep, hn::Mul(gy, gy)));
        acc[3][v] = hn::Add(acc[3][v], hn::IfThenElseZero(keep, hn::Mul(gx, res)));
        acc[4][v] = hn::Add(acc[4][v], hn::IfThenElseZero(keep, hn::Mul(gy, res)));
        acc[5][v] = hn::Add(acc[5][v], hn::IfThenElseZero(keep, hn::Abs(res)));
        n += static_cast<long long>(hn::CountTrue(dd, keep));
      }
    }
    if (x < gx1) fold();
    for (; x < gx1; ++x) {
      const int j = (x - gx0) % kChains;
      const double pw = w00 * pr[x] + w10 * pr[x + 1] + w01 * pr[x + w] + w11 * pr[x + w + 1];
      const double res = static_cast<double>(cr[x]) - pw;
      if (std::fabs(res) > clip) continue;
      const double gx = 0.5 * (static_cast<double>(cr[x + 1]) - cr[x - 1]);
      const double gy = 0.5 * (static_cast<double>(cr[x + w]) - cr[x - w]);
      total[0][j] += gx * gx;
      total[1][j] += gx * gy;
      total[2][j] += gy * gy;
      total[3][j] += gx * res;
      total[4][j] += gy * res;
      total[5][j] += std::fabs(res);
      ++n;
    }
  }
  fold();
  for (int k = 0; k < 6; ++k) {
    const double* t = total[k];
    s[k] = ((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]));
  }
  used = n;
}

}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace irnuc::detail {

HWY_EXPORT(IntegerCostsSimd);
HWY_EXPORT(LkSumsSimd);

void integer_costs(const float* p, const float* c, int w, int h, int gx, int iy, int m,
                   double* cost) noexcept {
  HWY_DYNAMIC_DISPATCH(IntegerCostsSimd)(p, c, w, h, gx, iy, m, cost);
}

void lk_sums(const float* p, const float* c, int w, int gx0, int gx1, int gy0, int gy1, int nx,
             int ny, const double* weights, double clip, double* s, long long& used) noexcept {
  HWY_DYNAMIC_DISPATCH(LkSumsSimd)(p, c, w, gx0, gx1, gy0, gy1, nx, ny, weights, clip, s, used);
}

}  // namespace irnuc::detail
#endif  // HWY_ONCE
