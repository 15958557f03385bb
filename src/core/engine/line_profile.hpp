// SPDX-License-Identifier: Apache-2.0
// Internal: column and row offsets learnt without registration, from robust per-frame line
// profiles counted only over views of the line that differ.
#pragma once

#include <cstddef>
#include <vector>

namespace irnuc::detail {

/// One family of lines (the columns, or the rows) of a frame and what they have shown.
///
/// Each measured frame gives every line a profile value: the median along the line of the frame
/// minus its box mean over the 2r+1 neighbouring lines (a line offset passes whole, a smooth
/// scene not), with that median's standard error from the line's MAD. A line's offset and the
/// scene's structure along it look alike in one view; they differ across views: the offset
/// stays while the scene's value changes. So a value is counted only when it differs from the
/// line's last `kViews` counted values by more than twice its error (a new view of the line),
/// and the estimate is the mean over counted views, shrunk by its own error (the larger of the
/// medians' errors and the views' own spread, over the views' number), and zero until
/// `min_views` views were counted: a still camera (one view) gets no correction.
struct LineProfile {
  static constexpr int kViews = 4;
  int lines = 0;
  std::vector<float> views;  // kViews past counted values per line, DN
  std::vector<float> sum;    // sum of the counted values, DN
  std::vector<float> se2;    // sum of their squared standard errors, DN^2
  std::vector<float> sq;     // sum of their squares, DN^2
  std::vector<float> count;  // views counted (forgetting keeps it at most `memory`)
  std::vector<float> value;  // the estimate applied, DN, zero mean over the lines

  void resize(int n);
  void clear();
  /// Counts this frame's profile (med, se: one per line) where it differs from every remembered
  /// view by more than `distinct` times its error, or everywhere when the camera `moved` across
  /// the lines since the last view. Cost O(lines).
  void count_views(const float* med, const float* se, double memory, float distinct, bool moved);
  /// Recomputes `value` from the counted views; returns its RMS (DN). Cost O(lines).
  double estimate(int min_views);
};

/// The profile of the columns (columns = true) or rows of a w × h frame: per line, the median
/// of y minus its box mean over 2r+1 lines (clipped at the border) along the line, every
/// `step`-th sample, into med, and the median's standard error into se (DN). hp (w·h floats),
/// tmp and acc are scratch (reserved by the caller: w + 1 and max(w, h) elements allocate
/// nothing). Cost O(w·h / step) plus O(w·h) for the box means.
void measure_line_profile(const float* y, int w, int h, bool columns, int r, int step, float* hp,
                          std::vector<float>& tmp, std::vector<double>& acc, float* med, float* se);

}  // namespace irnuc::detail
