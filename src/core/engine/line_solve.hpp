// SPDX-License-Identifier: Apache-2.0
// Internal: line offsets (one per column, or per row) solved by least squares from the
// differences that registered frame pairs measure, with forgetting.
#pragma once

#include <cstddef>
#include <vector>

namespace irnuc::detail {

/// The normal equations of line offsets c(0..n−1) under difference constraints
/// c(x) − c(x + d) = t, |d| ≤ band, kept as a symmetric band matrix (band + 1 diagonals).
///
/// A pair at displacement d constrains every line x with its partner x + d. Splitting each
/// constraint half to either side (a Jacobi step) learns a wave of wavelength λ only as fast
/// as (d/λ)² per pair, so wide bands and shading took hundreds of pairs; the least-squares
/// solution of all the constraints kept (forgotten at the rate 1/memory) has them after a few.
/// The offsets' mean is not observable from differences: a small ridge (a fraction `ridge` of
/// the mean diagonal) pins it, and any other unobserved mode, to zero.
struct LineSystem {
  int n = 0, band = 0;
  std::vector<double> a;  // a[i·(band+1) + k]: the normal matrix at (i, i − k), k = 0..band
  std::vector<double> b;  // the right-hand side

  /// n lines, displacements up to `band` lines (clipped to n − 1). Allocates O(n·band).
  void resize(int lines, int max_band);
  void clear();
  /// Multiplies what is kept by `keep` (in [0, 1]). Cost O(n·band).
  void decay(double keep) noexcept;
  /// Adds c(x) − c(x + d) = t with weight w (w > 0; |d| ≤ band and both lines inside).
  /// Cost O(1).
  void add(int x, int d, double t, double w) noexcept;
  /// The least-squares offsets into c (n values, zero mean); returns false, leaving c as it
  /// was, when nothing is kept or the system is not positive definite or its solution exceeds 2^36
  /// DN (a crafted state). `work` is resized to n·(band + 2) once. Cost O(n·band²).
  bool solve(float* c, double ridge, std::vector<double>& work) const noexcept;
};

}  // namespace irnuc::detail
