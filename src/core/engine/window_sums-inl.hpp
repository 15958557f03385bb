// SPDX-License-Identifier: Apache-2.0
// Internal: the one clipped window-sum engine (sum and sum of squares over the (2r+1)² window
// clipped to the frame, streamed row by row with column sums) of every local mean and variance.
//
// Included once per Highway target inside the including file's HWY_NAMESPACE ("-inl"
// convention), and once for the static target by the scalar callers, which run it on one-lane
// descriptors (hn::CappedTag<T, 1>): the scalar path is this code at one lane.
//
// Two horizontal orders. Column sums are the same elementwise operations at any lane count,
// so they agree bit for bit everywhere. The horizontal window sum is either
//  * a padded prefix, pre[j] = Σ col[0 .. j−r−1] (one difference per window; SIMD, in-register
//    prefix over lanes): the Kalman kernels; or
//  * a running sum (add the column entering, subtract the one leaving): box_mean and the rival
//    filters.
// For integer sums the two are the same integers. For double sums of f32 samples they round
// differently, and each caller keeps the order its results have always had (bit-identical
// outputs); the prefix order of double sums depends on the lane count.
#if defined(IRNUC_WINDOW_SUMS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef IRNUC_WINDOW_SUMS_INL_H_
#undef IRNUC_WINDOW_SUMS_INL_H_
#else
#define IRNUC_WINDOW_SUMS_INL_H_
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <hwy/highway.h>

#include "engine/kalman_kernel.hpp"
#include "irnuc/frame.hpp"

HWY_BEFORE_NAMESPACE();
namespace irnuc::detail {
namespace HWY_NAMESPACE {
namespace wsum {
namespace hn = hwy::HWY_NAMESPACE;

/// Column-sum lanes for samples of type In: u32 for u8/u16 (as many lanes as floats; exact,
/// and the prefix wraps mod 2³²), f64 for f32.
template <class In>
struct AccOf {
  using type = std::uint32_t;
};
template <>
struct AccOf<float> {
  using type = double;
};

/// The rows of the window of row y, [lo(y), hi(y)]: the paper's clipped window.
struct ClippedRows {
  int r, h;
  int lo(int y) const { return std::max(0, y - r); }
  int hi(int y) const { return std::min(h - 1, y + r); }
};
/// The rows of the window of row y from tables (WindowBounds: kalman-dg's shrinking window).
/// Both bounds must be non-decreasing in y.
struct TableRows {
  const int* l;
  const int* u;
  int lo(int y) const { return l[y]; }
  int hi(int y) const { return u[y]; }
};

/// Permutation tables of an inclusive in-register prefix sum (log2(N) shift-and-add steps) and
/// the broadcast of the last lane that carries the running total into the next vector. At one
/// lane there are no steps: the prefix is the sequential sum.
template <class D>
struct PrefixTables {
  using T = hn::TFromD<D>;
  using TI = hwy::MakeSigned<T>;
  using Idx = decltype(hn::SetTableIndices(D(), static_cast<const TI*>(nullptr)));
  static constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(T);
  Idx shift[8];
  hn::Mask<D> low[8];
  Idx last;
  int steps = 0;

  explicit PrefixTables(D d) {
    const std::size_t n = hn::Lanes(d);
    HWY_ALIGN TI idx[kMax];
    for (std::size_t k = 1; k < n; k *= 2, ++steps) {
      for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<TI>(i >= k ? i - k : 0);
      shift[steps] = hn::SetTableIndices(d, idx);
      low[steps] = hn::FirstN(d, k);
    }
    for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<TI>(n - 1);
    last = hn::SetTableIndices(d, idx);
  }
};

template <class D, class V>
HWY_INLINE V InclusivePrefix(D /*d*/, V v, const PrefixTables<D>& tab) {
  for (int s = 0; s < tab.steps; ++s)
    v = hn::Add(v, hn::IfThenZeroElse(tab.low[s], hn::TableLookupLanes(v, tab.shift[s])));
  return v;
}

/// Loads samples of type In as accumulator lanes of DA (u8/u16 → u32 or f64, f32 → f64).
template <class DA, class In>
HWY_INLINE hn::Vec<DA> LoadAcc(DA da, const In* HWY_RESTRICT p) {
  using TA = hn::TFromD<DA>;
  if constexpr (std::is_same_v<TA, double> && !std::is_same_v<In, float>) {
    const hn::Rebind<std::int32_t, DA> di;
    return hn::PromoteTo(da, hn::PromoteTo(di, hn::LoadU(hn::Rebind<In, DA>(), p)));
  } else {
    return hn::PromoteTo(da, hn::LoadU(hn::Rebind<In, DA>(), p));
  }
}

/// One vertical step of the column sums (col += add, then col −= sub, elementwise), fused with
/// the horizontal prefix over the updated sums when kPrefix (`pre` points at prefix[r+1], so
/// pre[x] = Σ col[0..x]). Integer sums wrap mod 2³² (exact differences).
template <bool kAdd, bool kSub, bool kPrefix, class DA, class In>
HWY_INLINE void ColumnsAndPrefix(DA da, const In* HWY_RESTRICT add, const In* HWY_RESTRICT sub,
                                 hn::TFromD<DA>* HWY_RESTRICT col, hn::TFromD<DA>* HWY_RESTRICT pre,
                                 int w, const PrefixTables<DA>& tab) {
  using TA = hn::TFromD<DA>;
  const int n = static_cast<int>(hn::Lanes(da));
  auto carry = hn::Zero(da);
  int x = 0;
  for (; x + n <= w; x += n) {
    auto c = hn::LoadU(da, col + x);
    if constexpr (kAdd) c = hn::Add(c, LoadAcc(da, add + x));
    if constexpr (kSub) c = hn::Sub(c, LoadAcc(da, sub + x));
    if constexpr (kAdd || kSub) hn::StoreU(c, da, col + x);
    if constexpr (kPrefix) {
      const auto p = hn::Add(InclusivePrefix(da, c, tab), carry);
      hn::StoreU(p, da, pre + x);
      carry = hn::TableLookupLanes(p, tab.last);
    }
  }
  TA run = hn::GetLane(carry);
  for (; x < w; ++x) {
    TA c = col[x];
    if constexpr (kAdd) c += static_cast<TA>(add[x]);
    if constexpr (kSub) c -= static_cast<TA>(sub[x]);
    col[x] = c;
    if constexpr (kPrefix) {
      run += c;
      pre[x] = run;
    }
  }
}

/// Adds (or subtracts) rows [from, to] of the input to the column sums.
template <class DA, class In>
HWY_INLINE void AddRows(DA da, ConstView<In> in, int from, int to, bool sub,
                        hn::TFromD<DA>* HWY_RESTRICT col) {
  using TA = hn::TFromD<DA>;
  const int n = static_cast<int>(hn::Lanes(da)), w = in.width;
  for (int yy = from; yy <= to; ++yy) {
    const In* HWY_RESTRICT row = in.row(yy);
    int x = 0;
    for (; x + n <= w; x += n) {
      const auto c = hn::LoadU(da, col + x), v = LoadAcc(da, row + x);
      hn::StoreU(sub ? hn::Sub(c, v) : hn::Add(c, v), da, col + x);
    }
    for (; x < w; ++x)
      col[x] = sub ? col[x] - static_cast<TA>(row[x]) : col[x] + static_cast<TA>(row[x]);
  }
}

/// Adds (or subtracts) the squares of rows [from, to] to double column sums (exact for integer
/// samples: v² < 2³², and the sums stay < 2⁵³).
template <class In>
HWY_INLINE void AddSquares(ConstView<In> in, int from, int to, bool sub, double* HWY_RESTRICT col) {
  const int w = in.width;
  for (int yy = from; yy <= to; ++yy) {
    const In* HWY_RESTRICT row = in.row(yy);
    if (sub) {
      for (int x = 0; x < w; ++x) {
        const double v = static_cast<double>(row[x]);
        col[x] -= v * v;
      }
    } else {
      for (int x = 0; x < w; ++x) {
        const double v = static_cast<double>(row[x]);
        col[x] += v * v;
      }
    }
  }
}

/// Right of the image the clipped window ends: the padded prefix stays at the row total.
template <class TA>
HWY_INLINE void PadPrefix(TA* HWY_RESTRICT pre, int w, int r) {
  const TA total = pre[w - 1];
  for (int k = 0; k < r; ++k) pre[w + k] = total;
}

/// Moves the column sums to the window of row y (rows.lo(y) .. rows.hi(y); y == y0 starts a
/// band from its halo, so bands are independent) and, with kPrefix, rebuilds the padded prefix
/// (`prefix` holds width + 2r + 1 values, the first r + 1 zero). Both bounds are non-decreasing
/// in y: the rows entering are added and the rows leaving subtracted (one each inside the image
/// for the clipped window, several near the border for kalman-dg's); the last of each is fused
/// with the prefix pass.
template <bool kPrefix, class DA, class In, class Rows>
HWY_INLINE void AdvanceWindow(DA da, ConstView<In> in, const Rows& rows, int r, int y, int y0,
                              hn::TFromD<DA>* col, hn::TFromD<DA>* prefix,
                              const PrefixTables<DA>& tab) {
  using TA = hn::TFromD<DA>;
  const int w = in.width;
  TA* pre = kPrefix ? prefix + r + 1 : nullptr;
  if (y == y0) {
    std::fill(col, col + w, TA{0});
    AddRows(da, in, rows.lo(y0), rows.hi(y0), false, col);
    ColumnsAndPrefix<false, false, kPrefix>(da, static_cast<const In*>(nullptr),
                                            static_cast<const In*>(nullptr), col, pre, w, tab);
  } else {
    const int add_to = rows.hi(y), sub_to = rows.lo(y) - 1;
    const bool add = add_to > rows.hi(y - 1), sub = sub_to >= rows.lo(y - 1);
    if (add) AddRows(da, in, rows.hi(y - 1) + 1, add_to - 1, false, col);
    if (sub) AddRows(da, in, rows.lo(y - 1), sub_to - 1, true, col);
    const In* ar = add ? in.row(add_to) : nullptr;
    const In* sr = sub ? in.row(sub_to) : nullptr;
    if (add && sub)
      ColumnsAndPrefix<true, true, kPrefix>(da, ar, sr, col, pre, w, tab);
    else if (add)
      ColumnsAndPrefix<true, false, kPrefix>(da, ar, sr, col, pre, w, tab);
    else if (sub)
      ColumnsAndPrefix<false, true, kPrefix>(da, ar, sr, col, pre, w, tab);
    else if constexpr (kPrefix)
      ColumnsAndPrefix<false, false, true>(da, ar, sr, col, pre, w, tab);
  }
  if constexpr (kPrefix) PadPrefix(pre, w, r);
}

/// AdvanceWindow for the squared samples, in double lanes DD. All rows entering are added
/// before the rows leaving are subtracted (the order the edge-aware R has always used; any
/// order gives the same sums for integer samples), then the prefix is rebuilt when kPrefix.
template <bool kPrefix, class DD, class In, class Rows>
HWY_INLINE void AdvanceSquares(DD dd, ConstView<In> in, const Rows& rows, int r, int y, int y0,
                               double* col, double* prefix, const PrefixTables<DD>& tab) {
  const int w = in.width;
  if (y == y0) {
    std::fill(col, col + w, 0.0);
    AddSquares(in, rows.lo(y0), rows.hi(y0), false, col);
  } else {
    AddSquares(in, rows.hi(y - 1) + 1, rows.hi(y), false, col);
    AddSquares(in, rows.lo(y - 1), rows.lo(y) - 1, true, col);
  }
  if constexpr (kPrefix) {
    ColumnsAndPrefix<false, false, true>(dd, static_cast<const In*>(nullptr),
                                         static_cast<const In*>(nullptr), col, prefix + r + 1, w,
                                         tab);
    PadPrefix(prefix + r + 1, w, r);
  }
}

/// Window sum of the columns [lo, hi] from the padded prefix (the integer difference wraps mod
/// 2³² and is exact for windows < 2³¹).
template <class TA>
HWY_INLINE double WindowSum(const TA* prefix, int lo, int hi, int r) {
  if constexpr (std::is_same_v<TA, double>)
    return prefix[hi + 1 + r] - prefix[lo + r];
  else
    return static_cast<std::int32_t>(prefix[hi + 1 + r] - prefix[lo + r]);
}

/// Accumulator lanes next to float lanes DF: u32 as many as the floats, or f64 half as many.
template <class DF, class In>
using AccTag = std::conditional_t<std::is_same_v<typename AccOf<In>::type, double>,
                                  hn::Repartition<double, DF>, hn::RebindToUnsigned<DF> >;

/// The column sums and padded prefix of a worker's KalmanWorkspace, on lanes DA (AccTag of the
/// kernel's float lanes, or one lane for the scalar reference).
template <class DA>
struct WindowColumns {
  using TA = hn::TFromD<DA>;
  DA da;
  PrefixTables<DA> tab{da};
  TA* col;
  TA* prefix;
  int r;
  WindowColumns(KalmanWorkspace& ws, int radius) : r(radius) {
    if constexpr (std::is_same_v<TA, double>) {
      col = ws.colsum_d();
      prefix = ws.prefix_d();
    } else {
      col = reinterpret_cast<TA*>(ws.colsum_i());
      prefix = ws.prefix_i();
    }
    std::fill(prefix, prefix + r + 1, TA{0});  // left of the image: empty window part
  }
  template <class In, class Rows>
  HWY_INLINE void Advance(ConstView<In> in, const Rows& rows, int y, int y0) {
    AdvanceWindow<true>(da, in, rows, r, y, y0, col, prefix, tab);
  }
  HWY_INLINE double Sum(int lo, int hi) const { return WindowSum(prefix, lo, hi, r); }
};

/// The same for the squared samples (double lanes DD; the workspace needs `squares`).
template <class DD>
struct SquareColumns {
  DD dd;
  PrefixTables<DD> tab{dd};
  double* col;
  double* prefix;
  int r;
  SquareColumns(KalmanWorkspace& ws, int radius)
      : col(ws.colsum_sq()), prefix(ws.prefix_sq()), r(radius) {
    if (prefix) std::fill(prefix, prefix + r + 1, 0.0);
  }
  template <class In, class Rows>
  HWY_INLINE void Advance(ConstView<In> in, const Rows& rows, int y, int y0) {
    AdvanceSquares<true>(dd, in, rows, r, y, y0, col, prefix, tab);
  }
  HWY_INLINE double Sum(int lo, int hi) const { return WindowSum(prefix, lo, hi, r); }
};

/// The engine alone over rows [y0, y1) (window_sums): sum[i] (and sq[i] unless null) of the
/// clipped window of pixel i = y·width + x, on lanes DA (sums) and DD (squares).
template <class DA, class DD, class In>
HWY_INLINE void ClippedSums(ConstView<In> in, int r, int y0, int y1, KalmanWorkspace& ws,
                            double* sum, double* sq) {
  if (y0 >= y1) return;
  WindowColumns<DA> cols(ws, r);
  SquareColumns<DD> squares(ws, r);
  const ClippedRows rows{r, in.height};
  const int w = in.width;
  for (int y = y0; y < y1; ++y) {
    cols.Advance(in, rows, y, y0);
    if (sq) squares.Advance(in, rows, y, y0);
    for (int x = 0; x < w; ++x) {
      const int lo = std::max(0, x - r), hi = std::min(w - 1, x + r);
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      sum[i] = cols.Sum(lo, hi);
      if (sq) sq[i] = squares.Sum(lo, hi);
    }
  }
}

/// The running horizontal order: calls emit(x, s, q, cols) for x = 0 .. w−1 with s (q) the sum
/// of col (col2, if not null) over the clipped columns [x−r, x+r] and cols their number.
template <class TA, class Emit>
HWY_INLINE void RunningRow(const TA* HWY_RESTRICT col, const TA* HWY_RESTRICT col2, int w, int r,
                           Emit&& emit) {
  TA s{0}, q{0};
  for (int x = 0; x <= std::min(w - 1, r); ++x) {
    s += col[x];
    if (col2) q += col2[x];
  }
  for (int x = 0; x < w; ++x) {
    emit(x, s, q, std::min(w - 1, x + r) - std::max(0, x - r) + 1);
    if (x + r + 1 < w) {
      s += col[x + r + 1];
      if (col2) q += col2[x + r + 1];
    }
    if (x - r >= 0) {
      s -= col[x - r];
      if (col2) q -= col2[x - r];
    }
  }
}

/// The clipped window sums of a whole frame in the running order, row by row: calls
/// row(y, rows, sums) with `rows` the window's row count and `sums(emit)` running RunningRow
/// over the row's column sums. `col` (and `col2`, for the squares; null = none) hold w values.
template <class TA, class In, class Row>
HWY_INLINE void RunningFrame(ConstView<In> in, int r, TA* col, double* col2, Row&& row) {
  const hn::ScalableTag<TA> da;
  const hn::ScalableTag<double> dd;
  const PrefixTables<hn::ScalableTag<TA> > tab(da);
  const PrefixTables<hn::ScalableTag<double> > tab2(dd);
  const ClippedRows rows{r, in.height};
  for (int y = 0; y < in.height; ++y) {
    AdvanceWindow<false>(da, in, rows, r, y, 0, col, static_cast<TA*>(nullptr), tab);
    if (col2) AdvanceSquares<false>(dd, in, rows, r, y, 0, col2, nullptr, tab2);
    row(y, rows.hi(y) - rows.lo(y) + 1, [&](auto&& emit) {
      if constexpr (std::is_same_v<TA, double>)
        RunningRow(col, col2, in.width, r, emit);
      else
        RunningRow(col, static_cast<const TA*>(nullptr), in.width, r, emit);
    });
  }
}

}  // namespace wsum
}  // namespace HWY_NAMESPACE
}  // namespace irnuc::detail
HWY_AFTER_NAMESPACE();

#endif  // include guard
