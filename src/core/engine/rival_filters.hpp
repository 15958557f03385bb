// SPDX-License-Identifier: Apache-2.0
// Internal: allocation-free spatial filters and input access shared by the rival methods.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "framework/pixel_dispatch.hpp"
#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// Mean of the 4 nearest neighbours (left, right, up, down) of each pixel of a dense w×h plane;
/// at borders the mean of the neighbours that exist; a 1×1 plane copies itself. O(w·h).
void four_neighbor_mean(const float* in, float* out, int w, int h) noexcept;

/// Mean over the (2r+1)² window clipped to the image of a dense w×h plane, by running sums in
/// double. `colsum` holds w doubles. O(w·h), independent of r.
void box_mean_plane(const float* in, float* out, int w, int h, int r, double* colsum) noexcept;

/// box_mean_plane's high-pass in two passes that can each run in parallel, bit for bit its
/// values (every column's running sum and every row's running horizontal sum in
/// box_mean_plane's order), without a plane of column sums.
/// box_mean_column_seeds: the window's column sums of the rows 0, every, 2·every, … for the
/// columns [x0, x1), into `seeds` (row k at seeds + k·w, ⌈h/every⌉ rows). O(h·(x1 − x0)).
void box_mean_column_seeds(const float* in, double* seeds, int w, int h, int r, int every, int x0,
                           int x1) noexcept;
/// box_mean_subtract_band: then, for the rows [y0, y1) of one band (y0 a seeded row, y1 − y0 ≤
/// every), out = in − the mean (as float): the column sums go on from the seed of row y0 in
/// `cols` ((y1 − y0)·w doubles of scratch), `sums` holds 5w doubles of scratch. `out` must not
/// overlap `in` (a band reads the rows of its neighbours). O(w·(y1 − y0)).
void box_mean_subtract_band(const float* in, const double* seed, float* out, int w, int h, int r,
                            int y0, int y1, double* cols, double* sums) noexcept;

/// Normalised Gaussian taps g[0..2r] ∝ exp(−(i−r)²/(2σ²)), summing to 1.
std::vector<float> gaussian_taps(double sigma, int r);

/// Separable Gaussian over the window clipped to the image, renormalised by the weight inside
/// it (exact for the 2-D clipped window since the weights are separable). `tmp` is a dense w×h
/// plane, `taps` 2r+1 values from gaussian_taps. O(w·h·r).
void gaussian_plane(const float* in, float* out, float* tmp, int w, int h, const float* taps,
                    int r) noexcept;

/// gaussian_plane's two passes over rows [y0, y1): horizontal from `in` into `tmp`, vertical
/// from `tmp` (every row of it that the window reaches) into `out`; the same values as
/// gaussian_plane, so that bands of rows can run in parallel (all of the horizontal pass
/// before the vertical one). O(w·(y1 − y0)·r) each.
void gaussian_rows_h(const float* in, float* tmp, int w, int y0, int y1, const float* taps,
                     int r) noexcept;
void gaussian_rows_v(const float* tmp, float* out, int w, int h, int y0, int y1, const float* taps,
                     int r) noexcept;

/// Local spatial variance (DN²) of the input over the clipped (2r+1)² window,
/// E[Y²] − E[Y]², clamped ≥ 0. `colsum` and `colsq` hold w doubles each. O(w·h), any r.
void local_variance(const AnyConstView& in, float* var, int r, double* colsum,
                    double* colsq) noexcept;

/// Median of v[0..n) (upper median for even n); reorders v. O(n) average.
float median_inplace(float* v, std::size_t n) noexcept;

/// The median of ascending s[0..n) (element n/2, as median_inplace's) into `median` and the
/// median of the deviations |s − median| (the MAD, the n/2-th smallest, as median_inplace of
/// them would give) into `mad`; both 0 for n = 0. O(n) on the sorted values.
void sorted_median_mad(const float* s, std::size_t n, float& median, float& mad) noexcept;

}  // namespace irnuc::detail
