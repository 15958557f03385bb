// SPDX-License-Identifier: Apache-2.0
// Internal: a smooth offset surface (bilinear over a coarse grid of nodes) solved by least
// squares from the block-mean differences that registered frame pairs measure, with forgetting.
#pragma once

#include <cstddef>
#include <vector>

namespace irnuc::detail {

/// s(x, y) = Σ_k θ_k·φ_k(x, y): bilinear hats on nodes every `cell` pixels, the last node
/// row and column at or beyond the frame's edge. A pair at displacement D measures, for each
/// block of the frame, the mean of s(x) − s(x + D) over it (the mean of a bilinear piece over
/// a rectangle is its value at the centre, so a block inside one cell is exact). Its normal
/// equations are kept dense (K = nodes, K² doubles) and forgotten like the line systems; the
/// surface's mean is pinned to zero by a small ridge.
struct ShadingSystem {
  int w = 0, h = 0, cell = 1, gx = 0, gy = 0, k = 0;
  std::vector<double> a;  // K×K normal matrix, row-major (both triangles kept)
  std::vector<double> b;  // right-hand side, K

  /// A w×h frame, nodes every `cell` pixels (cell ≥ 2). Allocates O(K²).
  void resize(int width, int height, int cell_px);
  void clear();
  void decay(double keep) noexcept;
  /// The bilinear weights of the (up to 4) nodes at (x, y) in pixels, clamped to the frame:
  /// node indices in idx, weights in wt; returns how many.
  int basis(double x, double y, int* idx, double* wt) const noexcept;
  /// Adds mean(s(p) − s(p + d)) = t over a block centred at p, with weight wgt. Cost O(64).
  void add(double px, double py, double dx, double dy, double t, double wgt) noexcept;
  /// The surface's value at (x, y) from nodes θ.
  double value(const float* theta, double x, double y) const noexcept;
  /// The least-squares nodes into theta (K values, zero mean); false, leaving theta, when
  /// nothing is kept or the system is not positive definite or its solution exceeds
  /// 2^36 DN (a crafted state). `work` grows to K² + K once.
  /// Cost O(K³/6).
  bool solve(float* theta, double ridge, std::vector<double>& work) const noexcept;
  /// Renders the surface of nodes θ into rows [y0, y1) of a w-wide plane. Cost O(w·(y1 − y0)).
  void render(const float* theta, float* plane, int y0, int y1) const noexcept;
};

}  // namespace irnuc::detail
